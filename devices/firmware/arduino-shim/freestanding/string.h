#pragma once
// Only for the cross check without newlib (Debian's gcc-arm-none-eabi ships
// no C library; libnewlib-arm-none-eabi is another ~370 MB): the
// <string.h> functions the firmware uses, declared as newlib declares them.
#include <stddef.h>

extern "C" {
void* memcpy(void* dest, const void* src, size_t n);
void* memset(void* s, int c, size_t n);
int memcmp(const void* a, const void* b, size_t n);
size_t strlen(const char* s);
int strcmp(const char* a, const char* b);
}
