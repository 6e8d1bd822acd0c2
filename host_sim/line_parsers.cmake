# The host tools' input parsers, in libraries of their own: vfsim law's
# strict CSV reader (src/csv.cpp), vflink's option, path and count checks
# (vflink/input.cpp, param_args.cpp) and vftrack's --world-stdin line parser
# (vftrack/input.cpp). The tools link them, and so do the libFuzzer
# harnesses (tests/fuzz), which include this file when the host tools are not
# configured.
add_library(vfsim_csv STATIC ${CMAKE_CURRENT_LIST_DIR}/src/csv.cpp)
target_include_directories(vfsim_csv PUBLIC ${CMAKE_CURRENT_LIST_DIR}/src)
target_link_libraries(vfsim_csv PUBLIC vfcore PRIVATE vf_warnings)

add_library(vflink_input STATIC ${CMAKE_CURRENT_LIST_DIR}/vflink/input.cpp ${CMAKE_CURRENT_LIST_DIR}/vflink/param_args.cpp)
target_include_directories(vflink_input PUBLIC ${CMAKE_CURRENT_LIST_DIR}/vflink)
target_link_libraries(vflink_input PUBLIC vfcore vfsim_csv PRIVATE vf_warnings)

add_library(vftrack_input STATIC ${CMAKE_CURRENT_LIST_DIR}/vftrack/input.cpp)
target_include_directories(vftrack_input PUBLIC ${CMAKE_CURRENT_LIST_DIR}/vftrack)
target_link_libraries(vftrack_input PRIVATE vf_warnings)
