# Top-level commands. Each target installs what is missing (cmake/setup.sh),
# configures a Release build in build/ and builds before running.

SHELL := /bin/bash
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_ARGS ?=
CDM := $(BUILD)/bin/cdm

.PHONY: all setup configure build build-cdm run test test-slow bench clean configure-asan fuzz test-asan docs

all: build

setup:
	@bash cmake/setup.sh

configure: setup
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS) > $(BUILD).configure.log 2>&1 || \
	  { cat $(BUILD).configure.log; exit 1; }
	@rm -f $(BUILD).configure.log

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# Only the program, for `make run` (the tests and benchmarks are most of a full build).
build-cdm: configure
	@cmake --build $(BUILD) -j $(JOBS) --target cdm

# The main job: CDM on Pendulum with the default preset.
RUN_DIR ?= runs/pendulum-cdm-s0
run: build-cdm
	$(CDM) train --env pendulum --algo cdm --seed 0 --out $(RUN_DIR) $(if $(wildcard $(RUN_DIR)/config.yaml),--resume,)

# The fast suite: unit and smoke tests.
test: build
	@cd $(BUILD) && ctest -L fast --output-on-failure -j $(JOBS)

# The slow learning thresholds.
test-slow: build
	@cd $(BUILD) && ctest -L slow --output-on-failure

# The benchmarks, their JSON results and the Markdown table of the target ratios. The
# PyTorch-Python peer (a measuring aid outside the project) joins the table when its script and
# python3-torch are present; it runs at its fastest here, as the benchmarks do: one BLAS thread,
# jemalloc without decay purging, and OpenBLAS's own choice of kernels for the processor
# (OPENBLAS_CORETYPE unset: an environment that sets it to Haswell holds the peer to AVX2 kernels
# on an AVX-512 machine, 1.22x slower on the ensemble update, docs/performance.md).
# VECTOR_PATH=avx2 (or baseline) forces that path of the hand-written loops (CDM_VECTOR_PATH,
# cdm/nn/vector_path.h) and writes latest-avx2.{json,md} beside latest.{json,md}.
RESULTS ?= bench/results
# PEER=path/to/torch_py_updates.py names the peer script (kept outside the repository).
PEER ?=
BENCH_ARGS ?=
VECTOR_PATH ?=
BENCH_OUT = $(RESULTS)/latest$(if $(VECTOR_PATH),-$(VECTOR_PATH),)
bench: build
	@mkdir -p $(RESULTS)
	CDM_VECTOR_PATH=$(VECTOR_PATH) $(BUILD)/bin/cdm_bench --benchmark_out=$(BENCH_OUT).json --benchmark_out_format=json $(BENCH_ARGS)
	@rm -f $(RESULTS)/peer.txt
	@if [ -n "$(PEER)" ] && [ -f "$(PEER)" ] && /usr/bin/python3 -c 'import torch' 2>/dev/null; then \
	  echo "peer: $(PEER) 17 6, 3 1"; \
	  for sizes in "17 6" "3 1"; do \
	    env -u OPENBLAS_CORETYPE OPENBLAS_NUM_THREADS=1 MALLOC_CONF=dirty_decay_ms:-1,muzzy_decay_ms:-1 \
	    LD_PRELOAD=$$(ls /usr/lib/x86_64-linux-gnu/libjemalloc.so.2 2>/dev/null) \
	    /usr/bin/python3 $(PEER) $$sizes >> $(RESULTS)/peer.txt || exit 1; \
	  done; \
	fi
	$(CDM) bench-report --results $(BENCH_OUT).json \
	  $$([ -f $(RESULTS)/peer.txt ] && echo --peer $(RESULTS)/peer.txt) --out $(BENCH_OUT).md
	@cat $(BENCH_OUT).md

# The sanitizer build (clang, AddressSanitizer + UndefinedBehaviorSanitizer, libFuzzer's coverage
# hooks) in build-asan/: `make test-asan` runs the fast suite in it (without the install and bench
# tests, which build or time the Release tree, and the Learning.* smoke threshold, set on the GCC
# Release build's numerics: clang's build scored -891 against its -800 on its earlier single-seed form, in 11 minutes).
# `make fuzz` runs each fuzz target for FUZZ_TIME seconds or FUZZ_RUNS inputs, whichever comes
# first, writing new inputs to build-asan/fuzz/work/.
# LibTorch's own reports are suppressed by the files in cmake/sanitizers/ (nothing of ours is).
ASAN_BUILD ?= build-asan
FUZZ_TIME ?= 600
FUZZ_RUNS ?= 1000000
FUZZ_TARGETS ?= config set csv metrics checkpoint
SANITIZER_ENV = ASAN_OPTIONS=detect_leaks=1:detect_odr_violation=0:abort_on_error=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/cmake/sanitizers/lsan.supp:print_suppressions=0 \
  UBSAN_OPTIONS=suppressions=$(CURDIR)/cmake/sanitizers/ubsan.supp:print_stacktrace=1:halt_on_error=1
configure-asan:
	@bash cmake/setup.sh --sanitizers
	@CC=clang-14 CXX=clang++-14 cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=Release -DCDM_SANITIZE=ON -DCDM_FUZZ=ON \
	  $(CMAKE_ARGS) > $(ASAN_BUILD).configure.log 2>&1 || { cat $(ASAN_BUILD).configure.log; exit 1; }
	@rm -f $(ASAN_BUILD).configure.log

test-asan: configure-asan
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	@cd $(ASAN_BUILD) && $(SANITIZER_ENV) ctest -L fast -E '^(install|bench)\.|^Learning$$' --output-on-failure -j $(JOBS)

fuzz: configure-asan
	@cmake --build $(ASAN_BUILD) -j $(JOBS) --target $(addprefix cdm_fuzz_,$(FUZZ_TARGETS))
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(ASAN_BUILD)/fuzz/work/$$t; \
	  $(SANITIZER_ENV) $(ASAN_BUILD)/bin/cdm_fuzz_$$t -max_total_time=$(FUZZ_TIME) -runs=$(FUZZ_RUNS) \
	    -rss_limit_mb=4096 -timeout=30 -print_final_stats=1 $(ASAN_BUILD)/fuzz/work/$$t fuzz/corpus/$$t \
	    > $(ASAN_BUILD)/fuzz/$$t.log 2>&1; status=$$?; \
	  echo "fuzz $$t: exit $$status, $$(grep -h 'stat::number_of_executed_units' $(ASAN_BUILD)/fuzz/$$t.log) \
	    $$(grep -h 'Done [0-9]* runs in' $(ASAN_BUILD)/fuzz/$$t.log) (log: $(ASAN_BUILD)/fuzz/$$t.log)"; \
	  test $$status -eq 0 || { tail -40 $(ASAN_BUILD)/fuzz/$$t.log; exit 1; }; \
	done

# The library's API reference (Doxygen over the public headers, docs/api/Doxyfile) into
# $(BUILD)/docs/html/; a warning fails it.
docs:
	@bash cmake/setup.sh
	@mkdir -p $(BUILD)/docs
	@CDM_DOCS_OUT=$(abspath $(BUILD))/docs doxygen docs/api/Doxyfile
	@echo "docs: $(BUILD)/docs/html/index.html"

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
