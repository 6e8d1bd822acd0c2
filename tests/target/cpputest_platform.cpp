// Symbols CppUTest's armcc platform file leaves to the image
// (toolchain-notes, "CppUTest on the target").
#include <cstdlib>

extern "C" {
void (*PlatformSpecificSrand)(unsigned int) = std::srand;
int (*PlatformSpecificRand)(void) = std::rand;
// The DSO handle of static destructors registered with __cxa_atexit; one
// image is one "shared object".
void* __dso_handle = nullptr;
}
