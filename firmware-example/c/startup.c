/* Vector table and reset handler for the Cortex-M4F of QEMU's mps2-an386. */
#include <stdint.h>
#include <string.h>

extern uint32_t _stack_top, _sidata, _sdata, _edata, _sbss, _ebss;
int main(void);
void SysTick_Handler(void);
uint32_t stack_peak_bytes(void);

/* The lowest STACK_PAINT_BYTES of the stack are painted with STACK_PAINT before main, so that
 * stack_peak_bytes() finds how deep the stack has been used (up to that many bytes). */
#define STACK_PAINT_BYTES 32768u
#define STACK_PAINT 0x5354434bu

static uint32_t *stack_bottom(void) {
    return (uint32_t *)((char *)&_stack_top - STACK_PAINT_BYTES);
}

/* Not inlined, and leaving 64 words below its caller's stack pointer unpainted for itself. */
__attribute__((noinline)) static void paint_stack(void) {
    uint32_t *sp;
    __asm volatile("mov %0, sp" : "=r"(sp));
    for (uint32_t *p = stack_bottom(); p < sp - 64; p++) *p = STACK_PAINT;
}

uint32_t stack_peak_bytes(void) {
    const uint32_t *p = stack_bottom();
    while (p < &_stack_top && *p == STACK_PAINT) p++;
    return (uint32_t)((const char *)&_stack_top - (const char *)p);
}

static void default_handler(void) {
    for (;;) {
    }
}

void Reset_Handler(void) {
    /* Enable the FPU (CP10 and CP11 full access) before any float instruction. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm volatile("dsb\n isb");
    memcpy(&_sdata, &_sidata, (size_t)((char *)&_edata - (char *)&_sdata));
    memset(&_sbss, 0, (size_t)((char *)&_ebss - (char *)&_sbss));
    paint_stack();
    main();
    for (;;) {
    }
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))&_stack_top, /* initial stack pointer */
    Reset_Handler,
    default_handler, /* NMI */
    default_handler, /* HardFault */
    default_handler, /* MemManage */
    default_handler, /* BusFault */
    default_handler, /* UsageFault */
    0, 0, 0, 0,
    default_handler, /* SVCall */
    default_handler, /* DebugMonitor */
    0,
    default_handler, /* PendSV */
    SysTick_Handler,
};
