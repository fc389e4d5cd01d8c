/* QEMU mps2-an386 (Cortex-M4 with FPU): 4 MiB of code memory at 0, 4 MiB of RAM at 0x2000_0000.
   cortex-m-rt places .text/.rodata in FLASH, .data/.bss in RAM and the stack at the top of RAM. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
