/* port.h - what embedded/cortex-m/startup.c gives the bare-metal test. */
#ifndef MDQ_PORT_H
#define MDQ_PORT_H
#include <stdint.h>
uintptr_t mdq_port_sp(void);          /* current stack pointer */
void mdq_port_stack_paint(void);      /* fill the free stack below the caller with a pattern */
uintptr_t mdq_port_stack_low(void);   /* lowest stack address written since the paint */
uint64_t mdq_port_ticks(void);        /* SysTick ticks (processor clock) since reset */
void mdq_port_spin(uint32_t n);       /* exactly 2 n + 2 instructions (calibration) */
#endif
