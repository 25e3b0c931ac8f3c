# `make bench`: included from the top-level Makefile (which defines BUILD and `all`).
# Runs bench/bench.cpp (mdq vs OpenCV calibrateHandEye vs an Eigen LM maximum-likelihood
# reference), writes docs/benchmarks.md and draws docs/bench/*.png with gnuplot; then
# bench/plan_bench.c (planned vs random vs moveit-style stations) appends its section,
# then bench/weighted_bench.c (weighted vs unweighted refinement, ~2 s),
# then bench/reproj_bench.cpp (--method reprojection, and weighted refined on the
# same rendered stations; 24 cells x 30 rendered images, 3.5-6.5 min at load 6-7) its own,
# then bench/scale_bench.cpp (the camera scale on misprinted boards, its Cramer-Rao bound;
# ~25 s CPU; `--trials 400` for the long sweep) its own,
# then mdqd's, then bench/verify_bench.sh (mdq-verify's false alarms on 5 x 40 rendered
# held-out images, ~10 min at load 6-7), and last bench/fourdof_bench.cpp (four-axis SCARA /
# delta cells vs an Eigen ML reference and OpenCV, 24 cells x 100 trials, about a minute).
# then bench/holdout_bench.c (held-out error, change point; ~10 s) its own,
# and bench/twosession.sh on the two-session dataset named by MDQ_TWOSESSION_DATA when it
# is set (a line says it is skipped otherwise; `make bench-twosession` runs it alone),
# then test_grids --bench (checkerboard, ChArUco, circle grid vs OpenCV by distance bin,
# 576 rendered views, ~100 s of one core) its own.
# About 7-9 minutes on 2 cores. `make bench BENCH_FLAGS=--quick` for a fast smoke run.
BENCH_OUT   ?= docs
BENCH_WORK  ?= $(BUILD)/bench
BENCH_FLAGS ?=

bench: all bench-deps
	@mkdir -p $(BENCH_WORK) $(BENCH_OUT)/bench
	$(BUILD)/bin/mdq-bench $(BENCH_FLAGS) --out $(BENCH_OUT) --work $(BENCH_WORK) \
		--jhu examples/jhu_pairs.csv --calibrate $(BUILD)/bin/mdq-calibrate
	$(BUILD)/bin/mdq-plan-bench --board examples/sim_board.yaml --intrinsics examples/sim_camera.yaml \
		--cells 50 --trials 10 --candidates 1000 --out $(BENCH_WORK)/plan.md
	@cat $(BENCH_WORK)/plan.md >> $(BENCH_OUT)/benchmarks.md
	$(BUILD)/bin/mdq-weighted-bench --trials 300 --out $(BENCH_WORK)/weighted.md
	@cat $(BENCH_WORK)/weighted.md >> $(BENCH_OUT)/benchmarks.md
	$(BUILD)/bin/mdq-reproj-bench --cells 30 --rendered-cells 24 --out $(BENCH_WORK)/reproj.md
	@cat $(BENCH_WORK)/reproj.md >> $(BENCH_OUT)/benchmarks.md
	$(BUILD)/bin/mdq-scale-bench --trials 40 --recheck 400 --bound-draws 400 --out $(BENCH_WORK)/scale.md
	@cat $(BENCH_WORK)/scale.md >> $(BENCH_OUT)/benchmarks.md
	$(BUILD)/bin/mdq-drift-bench --trials 200 --out $(BENCH_WORK)/drift.md
	@cat $(BENCH_WORK)/drift.md >> $(BENCH_OUT)/benchmarks.md
	$(BUILD)/bin/mdq-holdout-bench --trials 200 --out $(BENCH_WORK)/holdout.md
	@cat $(BENCH_WORK)/holdout.md >> $(BENCH_OUT)/benchmarks.md
	nice $(BUILD)/bin/test_grids --bench $(BENCH_WORK)/grids.md \
		--per-bin $(if $(filter --quick,$(BENCH_FLAGS)),6,48)
	@cat $(BENCH_WORK)/grids.md >> $(BENCH_OUT)/benchmarks.md
	@$(MAKE) --no-print-directory bench-mdqd
	@$(MAKE) --no-print-directory bench-mdqd-md
	sh bench/verify_bench.sh $(BUILD) $(BENCH_WORK)/verify.md 5 40
	@cat $(BENCH_WORK)/verify.md >> $(BENCH_OUT)/benchmarks.md
	$(BUILD)/bin/mdq-fourdof-bench $(filter --quick,$(BENCH_FLAGS)) --out $(BENCH_WORK)/fourdof.md
	@cat $(BENCH_WORK)/fourdof.md >> $(BENCH_OUT)/benchmarks.md
	@$(MAKE) --no-print-directory bench-twosession
	@if command -v gnuplot >/dev/null 2>&1; then \
		for f in $(BENCH_WORK)/*.gp; do gnuplot "$$f" || exit 1; done; \
		echo "bench: plots in $(BENCH_OUT)/bench/"; \
	else echo "bench: gnuplot not found, no PNGs (scripts/install-bench-deps)"; fi

# mdqd alone (about 20 s): ingest rates, latency, and the 100 000-sample session with its
# goals (long sessions at fixed memory: sigmas always, ingest blocked <= 2 ms, p99 <= 5 ms
# at 20 000, within 1.05x of a full refine, memory per calibration) into docs/bench-mdqd.txt.
bench-mdqd: all
	@mkdir -p $(BENCH_OUT)
	@{ echo "# mdqd ingest and latency (build/bin/bench_ingest), $$(date -u '+%Y-%m-%d %H:%M UTC'), $$(nproc) CPUs, load average $$(cut -d' ' -f1-3 /proc/loadavg)"; \
	  $(BUILD)/bin/bench_ingest examples/demo.lcmlog examples/mdqd.yaml 10; } > $(BENCH_OUT)/bench-mdqd.txt.tmp
	@mv $(BENCH_OUT)/bench-mdqd.txt.tmp $(BENCH_OUT)/bench-mdqd.txt
	@cat $(BENCH_OUT)/bench-mdqd.txt

# the daemon's scale lines and goals, appended to docs/benchmarks.md (written by mdq-bench)
bench-mdqd-md:
	@{ echo; echo "## mdqd at scale (build/bin/bench_ingest, all of it in docs/bench-mdqd.txt)"; \
	  echo; head -1 $(BENCH_OUT)/bench-mdqd.txt | sed 's/^# /Run: /'; echo; echo '```'; \
	  grep -E '^(scale|goals|  )' $(BENCH_OUT)/bench-mdqd.txt; echo '```'; } >> $(BENCH_OUT)/benchmarks.md

bench-deps:
	@scripts/install-bench-deps

.PHONY: bench bench-mdqd bench-mdqd-md bench-deps bench-twosession

# A cell calibrated twice (bench/twosession.sh): only when MDQ_TWOSESSION_DATA names a folder
# with board.yaml, camera.yaml and a folder per session with its photos and robot.csv (the
# script's header). The dataset stays where it is; its output is appended to
# docs/benchmarks.md. Without it one line says it is skipped.
bench-twosession: all
	@mkdir -p $(BENCH_WORK) $(BENCH_OUT)
	@set -e; sh bench/twosession.sh $(BUILD)/bin "$$MDQ_TWOSESSION_DATA" $(BENCH_WORK)/twosession \
		> $(BENCH_WORK)/twosession.txt; cat $(BENCH_WORK)/twosession.txt; \
	if ! grep -q '^twosession: skipped' $(BENCH_WORK)/twosession.txt; then \
		{ echo; echo "## Two sessions of one cell (bench/twosession.sh on $$MDQ_TWOSESSION_DATA)"; echo; \
		  echo '```'; cat $(BENCH_WORK)/twosession.txt; echo '```'; } >> $(BENCH_OUT)/benchmarks.md; fi
