# Pure-virtual device interfaces (header-only).
add_library(vfhal INTERFACE)
target_include_directories(vfhal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
