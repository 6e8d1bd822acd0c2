# A firmware project that uses vfcore, either installed or as a subdirectory:
#   installed:  cmake -S . -B build -DCMAKE_PREFIX_PATH=<vfcore prefix>
#   source:     cmake -S . -B build -DVFCORE_SOURCE_DIR=<vfcore checkout>
# Cross-compiling works the same with -DCMAKE_TOOLCHAIN_FILE=<vfcore>/toolchain/cortex-m4f.cmake.
cmake_minimum_required(VERSION 3.25)
project(vfcore_consumer LANGUAGES CXX C ASM)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

set(VFCORE_SOURCE_DIR "" CACHE PATH "A vfcore source tree to build with add_subdirectory")
if(VFCORE_SOURCE_DIR)
  # Only the core: no tests, no host tools; the host board is the default.
  set(VF_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(VF_BUILD_HOST_TOOLS OFF CACHE BOOL "" FORCE)
  add_subdirectory(${VFCORE_SOURCE_DIR} vfcore EXCLUDE_FROM_ALL)
  add_library(vf::vfcore ALIAS vfcore)
else()
  find_package(vfcore 0.1 REQUIRED)
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vf::vfcore)
target_compile_options(consumer PRIVATE -fno-exceptions -fno-rtti)
if(CMAKE_CROSSCOMPILING)
  # A bare-metal image needs the C library's system-call stubs; a real
  # project brings its own start-up and linker script (see docs/porting.md).
  target_link_options(consumer PRIVATE --specs=nosys.specs)
  set_target_properties(consumer PROPERTIES SUFFIX ".elf")
endif()
