#pragma once
// Counts heap allocations made while a scope is alive: operator new / new[]
// through CppUTest's allocator hooks (so its leak detector stays on), and
// malloc / calloc / realloc from the project's own objects through the
// linker's --wrap. Eigen's own allocations are also trapped by EIGEN_NO_MALLOC
// in debug builds.
#include <cstddef>

namespace vf_test {

class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  std::size_t count() const;
};

}  // namespace vf_test
