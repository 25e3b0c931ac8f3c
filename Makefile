# mdq top-level targets. Everything builds with CMake into build/, programs in build/bin/.
#   make          build everything
#   make demo     replay the shipped dual-arm log through mdqd, print both cameras' X vs truth
#   make demo-csv mdq-calibrate on the shipped real example (42 jhu pairs)
#   make demo-plan mdq-plan -> FS100 job -> mdq-sim --job -> mdqd -> X vs truth (issue 13)
#   make test     every test (ctest), then the unit tests again under ASan + UBSan
#   make bench    benchmarks (bench/)
#   make fuzz / make lint / make valgrind   the hardening checks alone (also in make test)
#   make -C lib   the core alone with nothing but cc
#   make install [PREFIX=/usr/local] [DESTDIR=...]   programs, libmdq.so.0/.a, headers, mdq.pc,
#                 the CMake package, man pages, the systemd unit and /etc config (docs/install.md)
#   make deb      build/deb/mdq_<version>_<arch>.deb and mdq-dev_... (CPack, docs/install.md)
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

.PHONY: all deps demo demo-plan demo-csv test test-sanitize install deb clean
