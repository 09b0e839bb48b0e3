# pneudrive: the two commands an engineer needs, plus a few for developers.
#   make run    set up, build, run the reference cycle (examples/paper.json), write out/
#               paper.csv (trace), report.json (five-stage report), paper.png (Fig. 6 plot)
#   make test   set up, build, run every test
#   make fuzz   build the libFuzzer targets (clang) into build-fuzz and run each FUZZ_SECONDS
BUILD ?= build
JOBS  ?= 2
CMAKE_FLAGS ?=
FUZZ_SECONDS ?= 60
FUZZ_BUILD ?= build-fuzz
FUZZERS = params trace

.PHONY: all setup build run test bench bench-plant clean fuzz

all: build

setup:
	@sh scripts/setup.sh

build: setup
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

run: build
	@mkdir -p out
	$(BUILD)/pneudrive run examples/paper.json -o out/paper.csv --report --report-json out/report.json --plot out/paper.png

test: build
	@cd $(BUILD) && ctest --output-on-failure --no-tests=error -j $(JOBS)

# Speed and accuracy of a cycle, pneudrive (BDF, RK45) beside the SciPy peer (LSODA, Radau), at
# BENCH_RTOL; one side-by-side table, results in out/bench/ (docs/performance.md). Debian's
# python3 carries numpy and scipy (a python3 earlier on PATH may not).
BENCH_RTOL ?= 1e-6
BENCH_REPEAT ?= 200
PEER_REPEAT ?= 10
PYTHON ?= $(shell test -x /usr/bin/python3 && echo /usr/bin/python3 || echo python3)
# Then this build against BENCH_AGAINST (default d7a74b1, the engine before the netlist; built
# from git into out/bench/base-SHA once), alternating runs of both in one go (bench/against.py;
# BENCH_AGAINST= skips it). Between them the cost of `optimal --method direct` as a ratio to
# one cycle, counted (cycles in its JSON) and by callgrind's instructions (bench/ocp_cost.py).
BENCH_AGAINST ?= d7a74b1
BENCH_ROUNDS ?= 8
# BENCH_SET="KEY=VALUE ..." overrides parameters in both builds' runs of bench/against.py, e.g.
# BENCH_SET=control.dwell=0 for the cycle without the dwell at rest (issue 26's targets)
BENCH_SET ?=
bench: build
	@$(PYTHON) bench/compare.py --pneudrive $(BUILD)/pneudrive --rtol $(BENCH_RTOL) \
	  --repeat $(BENCH_REPEAT) --peer-repeat $(PEER_REPEAT)
	@$(PYTHON) bench/ocp_cost.py --pneudrive $(BUILD)/pneudrive
	@if [ -n "$(BENCH_AGAINST)" ]; then $(PYTHON) bench/against.py --pneudrive $(BUILD)/pneudrive \
	  --commit $(BENCH_AGAINST) --rtol $(BENCH_RTOL) --rounds $(BENCH_ROUNDS) --jobs $(JOBS) \
	  $(foreach kv,$(BENCH_SET),--set $(kv)); fi

# Real-time figures of the Modbus plant (docs/plant.md): step cost, lateness, overruns, beside
# the machine's own clock_nanosleep lateness. PLANT_SECONDS per case.
PLANT_SECONDS ?= 10
bench-plant: build
	@sh bench/plant_rt.sh $(BUILD) $(PLANT_SECONDS)

# Each fuzzer starts from the committed seeds (fuzz/corpus/NAME) and keeps what it finds in
# $(FUZZ_BUILD)/corpus/NAME; a failing input lands in $(FUZZ_BUILD)/artifacts/NAME/ (copy it to
# fuzz/corpus/NAME/regression_* once fixed). Stops at the first failure with its exit status.
# Leaks inside third-party libraries are suppressed as listed (with evidence) in fuzz/lsan.supp.
fuzz: setup
	@cmake -S . -B $(FUZZ_BUILD) -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DPNEU_FUZZ=ON -DPNEU_BUILD_TESTS=OFF $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZERS))
	@set -e; for f in $(FUZZERS); do \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$f $(FUZZ_BUILD)/artifacts/$$f; \
	  dict=""; if [ -f fuzz/$$f.dict ]; then dict="-dict=fuzz/$$f.dict"; fi; \
	  echo "fuzz_$$f: $(FUZZ_SECONDS) s"; \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/fuzz/lsan.supp:print_suppressions=0 \
	  $(FUZZ_BUILD)/fuzz/fuzz_$$f -max_total_time=$(FUZZ_SECONDS) -timeout=10 -print_final_stats=1 \
	    $$dict -artifact_prefix=$(FUZZ_BUILD)/artifacts/$$f/ $(FUZZ_BUILD)/corpus/$$f fuzz/corpus/$$f; \
	done

clean:
	rm -rf $(BUILD) out
