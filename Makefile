# mdq top-level targets. Everything builds with CMake into build/, programs in build/bin/.
#   make          build everything
#   make demo     replay the shipped dual-arm log through mdqd, print both cameras' X vs truth
#   make demo-csv mdq-calibrate on the shipped real example (42 jhu pairs)
#   make test     every test (ctest), then the unit tests again under ASan + UBSan
#   make bench    benchmarks (bench/); make bench-mdqd: the daemon's alone (~20 s)
#   make fuzz / make lint / make valgrind   the hardening checks alone (also in make test)
#   make -C lib   the core alone with nothing but cc
BUILD ?= build
ASAN_BUILD ?= build-asan
JOBS ?= $(shell nproc 2>/dev/null || echo 2)

all: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
	cmake --build $(BUILD) -j $(JOBS)

deps:
	@scripts/install-deps

demo: all
	@scripts/demo.sh $(BUILD)

demo-csv: all
	$(BUILD)/bin/mdq-calibrate --units m --input examples/jhu_pairs.csv

test: all
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	$(MAKE) test-sanitize

test-sanitize: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DMDQ_SANITIZE=ON >/dev/null
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
		ctest --output-on-failure -j $(JOBS) -L unit

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
	$(MAKE) -C lib clean

-include bench/bench.mk
-include fuzz/fuzz.mk

.PHONY: all deps demo demo-csv test test-sanitize clean
