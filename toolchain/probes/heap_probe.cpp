// Must NOT link as a firmware image: it allocates. The CTest
// firmware_heap_trap builds it and expects the heap trap's link error.
#include <cstdlib>

int main() {
  void* volatile p = std::malloc(16);
  return p == nullptr ? 1 : 0;
}
