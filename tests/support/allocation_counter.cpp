#include "support/allocation_counter.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

#include <cstdlib>

extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t size);
}

namespace {

std::size_t g_allocations = 0;
bool g_counting = false;

// Forwards to the allocator it replaces, counting each allocation.
class CountingAllocator : public TestMemoryAllocator {
 public:
  void wrap(TestMemoryAllocator* inner) { inner_ = inner; }
  TestMemoryAllocator* inner() const { return inner_; }
  char* alloc_memory(size_t size, const char* file, size_t line) override {
    ++g_allocations;
    return inner_->alloc_memory(size, file, line);
  }
  void free_memory(char* memory, size_t size, const char* file, size_t line) override {
    inner_->free_memory(memory, size, file, line);
  }
  const char* name() const override { return inner_->name(); }
  const char* alloc_name() const override { return inner_->alloc_name(); }
  const char* free_name() const override { return inner_->free_name(); }

 private:
  TestMemoryAllocator* inner_ = nullptr;
};

CountingAllocator g_new;
CountingAllocator g_new_array;

}  // namespace

extern "C" {
void* __wrap_malloc(std::size_t size) {
  if (g_counting) ++g_allocations;
  return __real_malloc(size);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  if (g_counting) ++g_allocations;
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t size) {
  if (g_counting) ++g_allocations;
  return __real_realloc(p, size);
}
}

namespace vf_test {

AllocationCounter::AllocationCounter() {
  g_allocations = 0;
  g_new.wrap(getCurrentNewAllocator());
  g_new_array.wrap(getCurrentNewArrayAllocator());
  setCurrentNewAllocator(&g_new);
  setCurrentNewArrayAllocator(&g_new_array);
  g_counting = true;
}

AllocationCounter::~AllocationCounter() {
  g_counting = false;
  setCurrentNewAllocator(g_new.inner());
  setCurrentNewArrayAllocator(g_new_array.inner());
}

std::size_t AllocationCounter::count() const { return g_allocations; }

}  // namespace vf_test
