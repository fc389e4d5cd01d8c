#include "semihosting.h"

#define SYS_OPEN 0x01
#define SYS_WRITE 0x05
#define SYS_EXIT_EXTENDED 0x20
#define ADP_STOPPED_APPLICATION_EXIT 0x20026

static int32_t semihost(int32_t op, const void *arg) {
    register int32_t r0 __asm("r0") = op;
    register const void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/* The host's standard output: ":tt" opened for writing (mode 4, "w"), once. */
static int32_t stdout_handle = -1;

void sh_puts(const char *s) {
    if (stdout_handle < 0) {
        const uint32_t open[3] = { (uint32_t)":tt", 4, 3 };
        stdout_handle = semihost(SYS_OPEN, open);
    }
    uint32_t len = 0;
    while (s[len] != 0) len++;
    const uint32_t write[3] = { (uint32_t)stdout_handle, (uint32_t)s, len };
    semihost(SYS_WRITE, write);
}

void sh_putu(int32_t x) {
    char buf[12];
    int i = sizeof buf - 1;
    uint32_t u = x < 0 ? (uint32_t)(-(int64_t)x) : (uint32_t)x;
    buf[i] = 0;
    do {
        buf[--i] = (char)('0' + u % 10u);
        u /= 10u;
    } while (u != 0 && i > 1);
    if (x < 0) buf[--i] = '-';
    sh_puts(&buf[i]);
}

void sh_puthex64(uint64_t x) {
    char buf[17];
    for (int i = 15; i >= 0; i--) {
        buf[i] = "0123456789abcdef"[x & 0xfu];
        x >>= 4;
    }
    buf[16] = 0;
    sh_puts(buf);
}

void sh_exit(int32_t status) {
    const uint32_t block[2] = { ADP_STOPPED_APPLICATION_EXIT, (uint32_t)status };
    semihost(SYS_EXIT_EXTENDED, block);
    for (;;) {
    }
}
