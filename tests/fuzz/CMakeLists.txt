# libFuzzer harnesses. Configure with clang and instrument the
# libraries too (tests/fuzz/run-short does both):
#   CC=clang CXX=clang++ cmake -S . -B build/fuzz -DVF_FUZZ=ON \
#     -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined"
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VF_FUZZ=ON needs clang (libFuzzer): CC=clang CXX=clang++")
endif()

function(vf_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE vfruntime vf_warnings)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

vf_add_fuzzer(fuzz_protocol)   # the frame decoder on raw bytes
vf_add_fuzzer(fuzz_payloads)   # frames with valid CRCs: every payload decoder, round trips
vf_add_fuzzer(fuzz_requests)   # task, parameter, command, measurement decoders into the Controller
vf_add_fuzzer(fuzz_passivity)  # random tasks, ParamSets, measurements, pushes: every tick passive

# The host tools' line parsers: the libraries vflink and vftrack link
# (host_sim/line_parsers.cmake, included here when the tools are not built).
if(NOT TARGET vflink_input)
  include(${PROJECT_SOURCE_DIR}/host_sim/line_parsers.cmake)
endif()
vf_add_fuzzer(fuzz_vflink_lines)   # option numbers, path CSV, task size
target_link_libraries(fuzz_vflink_lines PRIVATE vflink_input)
vf_add_fuzzer(fuzz_vftrack_lines)  # --world-stdin lines
target_link_libraries(fuzz_vftrack_lines PRIVATE vftrack_input)

# Writes the seed corpus (committed under corpus/) from real messages.
add_executable(fuzz_seed_corpus seed_corpus.cpp)
target_link_libraries(fuzz_seed_corpus PRIVATE vfcore vf_warnings)
