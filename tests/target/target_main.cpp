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
  // hang or fault is attributable.
  const char* argv[] = {"tests", "-v"};
  const int failures = CommandLineTestRunner::RunAllTests(2, argv);
  std::exit(failures == 0 ? 0 : 1);
}
