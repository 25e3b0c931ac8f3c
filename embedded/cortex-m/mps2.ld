/* mps2.ld - QEMU's MPS2 Cortex-M boards (mps2-an500 = Cortex-M7, mps2-an386 = Cortex-M4):
   everything - vectors, code, data, heap for newlib's stdio, stack - in the 4 MB ZBT SSRAM1
   at address 0, which QEMU loads the ELF into directly (no copy from flash needed). */
ENTRY(Reset_Handler)
MEMORY { RAM (rwx) : ORIGIN = 0x00000000, LENGTH = 4M }
STACK_SIZE = 64K;
SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > RAM
    .ARM.exidx : { *(.ARM.exidx*) } > RAM
    .data : { . = ALIGN(8); *(.data*) . = ALIGN(8); } > RAM
    .bss (NOLOAD) : {
        . = ALIGN(8);
        __bss_start__ = .;
        *(.bss*) *(COMMON)
        . = ALIGN(8);
        __bss_end__ = .;
    } > RAM
    .heap (NOLOAD) : { . = ALIGN(8); end = .; __end__ = .; . += 512K; __heap_limit = .; } > RAM
    .stack (NOLOAD) : { . = ALIGN(8); __stack_limit = .; . += STACK_SIZE; __stack_top = .; } > RAM
}
