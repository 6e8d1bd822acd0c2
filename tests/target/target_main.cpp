// Entry point of every on-target test image (*-tests.elf): CppUTest's runner
// with its output on the semihosting console; the exit code becomes QEMU's,
// so CTest sees pass or fail.
#include <Eigen/Core>

#include <CppUTest/CommandLineTestRunner.h>

#include <cstdlib>

extern "C" void initialise_monitor_handles();

int main() {
  initialise_monitor_handles();
  // There is no command line under QEMU -kernel; "-v" names each test so a
  // hang or fault is attributable. VF_TARGET_EXCLUDE_TEST (set per suite in
  // tests/target/CMakeLists.txt) names one test that is known to fail on the
  // target only, with the reason recorded there.
#ifdef VF_TARGET_EXCLUDE_TEST
  const char* argv[] = {"tests", "-v", "-xn", VF_TARGET_EXCLUDE_TEST};
#else
  const char* argv[] = {"tests", "-v"};
#endif
  const int failures =
      CommandLineTestRunner::RunAllTests(static_cast<int>(sizeof argv / sizeof argv[0]), argv);
  std::exit(failures == 0 ? 0 : 1);
}
