# cmake -DCORE=<core dir> -P check_core_layers.cmake
# The folders of core/ are layers, and each may include only the ones below
# it (docs/architecture.md, "Layers of core/"):
#   vf/ (the fixture math and shared types)   nothing of the folders below
#   vf/protocol/ (the wire)                    vf/
#   vf/safety/ (detectors, latch, gates)       vf/, hal/
#   vf/runtime/ (the stages and the tick)      vf/, hal/, safety/
#   vf/link/ (the host link and the node)      everything above
# So no two folders include each other, and no wire type (protocol::) is
# seen below the host link (outside comments). Fails naming each file and
# line that breaks it.
cmake_policy(SET CMP0057 NEW)
if(NOT DEFINED CORE)
  message(FATAL_ERROR "check_core_layers.cmake: -DCORE= is required")
endif()
set(allowed_top "")
set(allowed_protocol "protocol")
set(allowed_safety "safety;hal")
set(allowed_runtime "runtime;safety;hal")
set(allowed_link "link;runtime;safety;protocol;hal")
set(folders protocol safety runtime link)
set(failed "")
file(GLOB top_files "${CORE}/include/vf/*.hpp" "${CORE}/src/*.cpp")
foreach(folder IN LISTS folders)
  file(GLOB files_${folder} "${CORE}/include/vf/${folder}/*.hpp" "${CORE}/src/${folder}/*.cpp")
endforeach()
set(files_top ${top_files})
foreach(layer top protocol safety runtime link)
  foreach(f IN LISTS files_${layer})
    # Only the lines that matter (a ';' in any other line would split it).
    file(STRINGS "${f}" lines REGEX "^#include \"vf/|protocol::")
    foreach(line IN LISTS lines)
      if(line MATCHES "^#include \"vf/([a-z_]+)/")
        set(used "${CMAKE_MATCH_1}")
        if(NOT used IN_LIST allowed_${layer})
          list(APPEND failed "${f}: the ${layer} layer includes vf/${used}/: ${line}")
        endif()
      elseif(line MATCHES "protocol::" AND NOT line MATCHES "^ *//" AND NOT layer STREQUAL "link" AND
             NOT layer STREQUAL "protocol")
        list(APPEND failed "${f}: a wire type below the host link: ${line}")
      endif()
    endforeach()
  endforeach()
  list(LENGTH files_${layer} count)
  message(STATUS "${layer}: ${count} files checked")
endforeach()
if(failed)
  string(REPLACE ";" "\n" failed "${failed}")
  message(FATAL_ERROR "${failed}")
endif()
