/* Output and exit status through ARM semihosting (QEMU -semihosting-config enable=on). */
#ifndef SEMIHOSTING_H
#define SEMIHOSTING_H
#include <stdint.h>

void sh_puts(const char *s);
void sh_putu(int32_t x);
void sh_puthex64(uint64_t x);
__attribute__((noreturn)) void sh_exit(int32_t status);
#endif
