cmake_minimum_required(VERSION 3.25)
project(vfcore VERSION 0.1.0 LANGUAGES CXX C ASM)
if(DEFINED VF_CPU_FLAGS)  # a cross build: its toolchain's CPU flags must be in use
  include(${PROJECT_SOURCE_DIR}/toolchain/check-cpu-flags.cmake)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VF_BUILD_HOST_TOOLS "Build host_sim tools (vfsim, vflink, vftrack)" ON)
option(VF_BUILD_TESTS "Build the CppUTest suites" ON)
set(VF_BOARD "host" CACHE STRING "Board folder under boards/ to build firmware for")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warnings are errors on the project's own code. Eigen and CppUTest come in as
# imported targets, so their headers are SYSTEM includes and stay quiet.
add_library(vf_warnings INTERFACE)
target_compile_options(vf_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror)

include(CTest)

# The host tools' command-line parsing (usage errors exit 2): host_sim/cli.
if(NOT CMAKE_CROSSCOMPILING)
  add_library(vf_cli INTERFACE)
  target_include_directories(vf_cli INTERFACE ${PROJECT_SOURCE_DIR}/host_sim/cli/include)
endif()

add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(boards)

if(VF_BUILD_HOST_TOOLS AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(host_sim)
endif()
if(VF_BUILD_TESTS)
  add_subdirectory(tests)
endif()
