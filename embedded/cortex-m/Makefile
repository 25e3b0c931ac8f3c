# Bare-metal libmdq test on QEMU's Cortex-M boards (docs/embedded.md), arm-none-eabi-gcc + newlib.
#   make -C embedded/cortex-m CPU=cortex-m7 run   (mps2-an500, double-precision FPU)
#   make -C embedded/cortex-m CPU=cortex-m4 run   (mps2-an386, single-precision FPU)
# builds lib/ with `make -C lib CROSS=arm-none-eabi- CPU=...`, links bare_test.c with the
# startup and linker script here and newlib's semihosting (rdimon), runs it under
# qemu-system-arm with semihosting, and fails unless it prints RESULT: PASS.
CPU     ?= cortex-m7
CROSS   ?= arm-none-eabi-
O       ?= build-$(CPU)
TOP      = ../..
MACHINE_cortex-m7 = mps2-an500
MACHINE_cortex-m4 = mps2-an386
FPU_cortex-m7 = -mfpu=fpv5-d16 -mfloat-abi=hard
FPU_cortex-m4 = -mfpu=fpv4-sp-d16 -mfloat-abi=hard
MCU      = -mcpu=$(CPU) -mthumb $(FPU_$(CPU))
CFLAGS   = -std=c99 -O2 -g -Wall -Wextra -DMDQ_BARE $(MCU) -ffunction-sections -fdata-sections
QEMU     = qemu-system-arm -M $(MACHINE_$(CPU)) -display none -monitor none -serial null \
           -semihosting-config enable=on,target=native -icount shift=0
TIMEOUT ?= 600

all: $(O)/bare_test.elf

$(O)/libmdq.a: $(wildcard $(TOP)/lib/*.c $(TOP)/lib/*.h)
	$(MAKE) -s -C $(TOP)/lib CROSS=$(CROSS) CPU=$(CPU) O=$(abspath $(O))

$(O)/bare_test.elf: bare_test.c startup.c port.h mps2.ld $(TOP)/tests/synth.h $(O)/libmdq.a
	$(CROSS)gcc $(CFLAGS) -I$(TOP)/lib -I$(TOP)/tests -I. --specs=rdimon.specs -nostartfiles \
		-T mps2.ld -Wl,--gc-sections bare_test.c startup.c $(O)/libmdq.a -lm -o $@

run: $(O)/bare_test.elf
	timeout $(TIMEOUT) $(QEMU) -kernel $< | tee $(O)/run.log
	grep -q '^RESULT: PASS' $(O)/run.log

clean:
	rm -rf build-cortex-m7 build-cortex-m4

.PHONY: all run clean
