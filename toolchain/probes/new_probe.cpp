// Must NOT link as a firmware image: operator new reaches malloc. The CTest
// firmware_new_trap builds it and expects the heap trap's link error.
int main() {
  int* volatile p = new int(3);
  return *p == 3 ? 0 : 1;
}
