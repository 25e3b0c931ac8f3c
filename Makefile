# mdq top-level targets. Everything builds with CMake into build/, programs in build/bin/.
#   make          build everything
#   make demo     replay the shipped dual-arm log through mdqd, print both cameras' X vs truth
#   make demo-csv mdq-calibrate on the shipped real example (42 jhu pairs)
#   make demo-plan mdq-plan -> FS100 job -> mdq-sim --job -> mdqd -> X vs truth
#   make test     every test (ctest), then the unit tests again under ASan + UBSan
#   make test-docs / make docs-examples   check / rewrite the outputs shown in the docs
#   make bench    benchmarks (bench/); make bench-mdqd: the daemon's alone (~20 s)
#   make fuzz / make lint / make valgrind   the hardening checks alone (also in make test)
#   make -C lib   the core alone with nothing but cc
#   make install [PREFIX=/usr/local] [DESTDIR=...]   programs, libmdq.so.0/.a, headers, mdq.pc,
#                 the CMake package, man pages, the systemd unit and /etc config (docs/install.md)
#   make deb      build/deb/mdq_<version>_<arch>.deb and mdq-dev_... (CPack, docs/install.md)
#   make test-cross  lib/ + its unit tests for aarch64 and armhf Linux under qemu-user
#                    (CROSS_ARCHS="aarch64" for one; make test runs aarch64 only, ~2.5 min)
BUILD ?= build
ASAN_BUILD ?= build-asan
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
PREFIX ?= /usr/local

all: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
	cmake --build $(BUILD) -j $(JOBS)

deps:
	@scripts/install-deps

demo: all
	@scripts/demo.sh $(BUILD)

demo-plan: all
	@scripts/demo-plan.sh $(BUILD)

demo-csv: all
	$(BUILD)/bin/mdq-calibrate --units m --input examples/jhu_pairs.csv

test: all
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	$(MAKE) test-sanitize
	$(MAKE) test-cross CROSS_ARCHS=aarch64

# Cross builds (docs/embedded.md): both arms take ~6 min on 2 busy cores, so
# make test keeps aarch64 only; `make test-cross` runs both.
CROSS_ARCHS ?= aarch64 armhf
test-cross:
	@scripts/install-cross-deps $(CROSS_ARCHS)
	@for a in $(CROSS_ARCHS); do tests/cross_linux.sh $$a $(BUILD)/cross-$$a || exit 1; done

# The examples shown in README.md and docs/ against their real output (also ctest test_docs);
# docs-examples writes the real outputs into the pages after an intended change.
test-docs: all
	scripts/doc-examples --build $(BUILD)

docs-examples: all
	scripts/doc-examples --update --build $(BUILD)

test-sanitize: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Debug -DMDQ_SANITIZE=ON >/dev/null
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
		ctest --output-on-failure -j $(JOBS) -L unit

install: all
	DESTDIR="$(DESTDIR)" cmake --install $(BUILD) --prefix "$(PREFIX)"

deb: all
	rm -f $(BUILD)/deb/*.deb
	cd $(BUILD) && cpack -G DEB
	@ls -l $(BUILD)/deb/*.deb

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
	$(MAKE) -C lib clean

-include bench/bench.mk
-include fuzz/fuzz.mk

# scripts/layers: the layering and size rules (upward includes, call circles, functions over
# 110 lines, files naming an issue), failing on any finding (layers-report: the counts only).
# scripts/format-check: the .c/.cpp files of lib/ drivers/ tools/ against .clang-format.
lint: layers format-check
layers:
	@scripts/layers
layers-report:
	@scripts/layers --report
format-check:
	@scripts/format-check

.PHONY: all deps demo demo-plan demo-csv test test-docs docs-examples test-sanitize test-cross \
	install deb clean layers layers-report format-check
