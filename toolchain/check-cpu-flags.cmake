# Included after project() by a cross build. The toolchain gives its CPU
# flags through CMAKE_<LANG>_FLAGS_INIT, which CMake uses only to create the
# CMAKE_<LANG>_FLAGS cache entries: a user's -DCMAKE_CXX_FLAGS=... replaces
# them, and the build then fails far from the cause (startup code assembled
# for the wrong instruction set). Name the cause here instead.
separate_arguments(vf_cpu_flag_list UNIX_COMMAND "${VF_CPU_FLAGS}")
foreach(var IN ITEMS CMAKE_C_FLAGS CMAKE_CXX_FLAGS CMAKE_ASM_FLAGS CMAKE_EXE_LINKER_FLAGS)
  foreach(flag IN LISTS vf_cpu_flag_list)
    string(FIND " ${${var}} " " ${flag} " at)
    if(at EQUAL -1)
      message(FATAL_ERROR
        "${var} is \"${${var}}\": it lacks ${flag}, one of the toolchain's CPU flags "
        "(${VF_CPU_FLAGS}), which a value given on the command line replaces. Add flags of "
        "your own to CMAKE_<LANG>_FLAGS_<CONFIG> instead (for example "
        "-DCMAKE_CXX_FLAGS_RELEASE=\"-O3 -DNDEBUG -g\"), or give the CPU flags with them.")
    endif()
  endforeach()
endforeach()
