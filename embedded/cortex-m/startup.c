/* startup.c - minimal Cortex-M reset for the bare-metal test (embedded/cortex-m): vector
   table, .bss cleared, FPU enabled (CPACR CP10/CP11 full access) when built with one,
   newlib's semihosting handles opened, main(), exit through semihosting (rdimon); and
   stack painting, so the test measures a call's stack on the target (port.h). */
#include <stdint.h>
#include <stdlib.h>

#include "port.h"

extern int main(void);
extern void initialise_monitor_handles(void);
extern uint32_t __bss_start__, __bss_end__, __stack_limit, __stack_top;

#define PAINT 0xC0FFEE11u

void Reset_Handler(void);
static void Fault_Handler(void)
{
    for (;;) {}
}

/* SysTick on the processor clock, counting its 2^24 wraps (port.h: mdq_port_ticks). */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
static volatile uint32_t systick_wraps;
static void SysTick_Handler(void)
{
    systick_wraps++;
}

uint64_t mdq_port_ticks(void)
{
    uint32_t w, c;
    do {
        w = systick_wraps;
        c = SYST_CVR;
    } while (w != systick_wraps);
    return ((uint64_t)w << 24) + (0xFFFFFFu - c);
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))(uintptr_t)&__stack_top, Reset_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, 0, 0, 0, 0,
    Fault_Handler, Fault_Handler, 0, Fault_Handler, SysTick_Handler,
};

__attribute__((naked)) void mdq_port_spin(uint32_t n)
{
    (void)n;
    __asm__ volatile("1: subs r0, r0, #1\n bne 1b\n bx lr\n");
}

uintptr_t mdq_port_sp(void)
{
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    return sp;
}

void mdq_port_stack_paint(void)
{
    uint32_t *p = &__stack_limit;
    uintptr_t top = mdq_port_sp() - 32u;   /* below this function's own frame */
    while ((uintptr_t)p < top) *p++ = PAINT;
}

uintptr_t mdq_port_stack_low(void)
{
    const uint32_t *p = &__stack_limit;
    while (p < &__stack_top && *p == PAINT) p++;
    return (uintptr_t)p;
}

__attribute__((naked, noreturn)) void Reset_Handler(void)
{
    __asm__ volatile(
        "ldr r0, =__bss_start__\n ldr r1, =__bss_end__\n movs r2, #0\n"
        "1: cmp r0, r1\n bhs 2f\n str r2, [r0], #4\n b 1b\n"
#if defined(__ARM_FP)
        "2: ldr r0, =0xE000ED88\n ldr r1, [r0]\n orr r1, r1, #(0xF << 20)\n str r1, [r0]\n"
        "dsb\n isb\n"
#else
        "2:\n"
#endif
        "bl reset_c\n");
}

__attribute__((used, noreturn)) void reset_c(void)
{
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0u;
    SYST_CSR = 7u;   /* enable, interrupt on wrap, processor clock */
    initialise_monitor_handles();
    exit(main());
}
