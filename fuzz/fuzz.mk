# fuzz/fuzz.mk - `make fuzz`: the libFuzzer targets for FUZZ_SECONDS (60) each.
# Included by the top-level Makefile (-include fuzz/fuzz.mk). `make test` runs the same
# through ctest (test fuzz_all, label fuzz).
FUZZ_SECONDS ?= 60

fuzz: deps
	FUZZ_SECONDS=$(FUZZ_SECONDS) scripts/fuzz

lint: all
	scripts/lint $(BUILD)

valgrind: all
	scripts/valgrind-tests $(BUILD)

.PHONY: fuzz lint valgrind
