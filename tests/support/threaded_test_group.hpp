#pragma once
// CppUTest's leak detector keeps its books without a lock, so code under test
// that allocates on several threads at once corrupts them ("Deallocating
// non-allocated memory", or a hang inside the detector). A test group whose
// tests run threaded studies turns the detector's new/delete off for its
// tests; the host-debug preset's AddressSanitizer still finds their leaks.
#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace vf_test {

struct ThreadedAllocations {
  static void setup() { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  static void teardown() { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

}  // namespace vf_test
