# Top-level commands. Each target installs what is missing (cmake/setup.sh),
# configures a Release build in build/ and builds before running.

BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_ARGS ?=
CDM := $(BUILD)/bin/cdm

.PHONY: all setup configure build run test test-slow bench clean

all: build

setup:
	@bash cmake/setup.sh

configure: setup
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_ARGS) > $(BUILD).configure.log 2>&1 || \
	  { cat $(BUILD).configure.log; exit 1; }
	@rm -f $(BUILD).configure.log

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

# The main job: CDM on Pendulum with the default preset.
RUN_DIR ?= runs/pendulum-cdm-s0
run: build
	$(CDM) train --env pendulum --algo cdm --seed 0 --out $(RUN_DIR) $(if $(wildcard $(RUN_DIR)/config.yaml),--resume,)

# The fast suite: unit and smoke tests.
test: build
	@cd $(BUILD) && ctest -L fast --output-on-failure -j $(JOBS)

# The slow learning thresholds.
test-slow: build
	@cd $(BUILD) && ctest -L slow --output-on-failure

# The benchmarks, their JSON results and the Markdown table of the target ratios. The
# PyTorch-Python peer (a measuring aid outside the project) joins the table when its script and
# python3-torch are present; it runs at its fastest here, as the benchmarks do: one BLAS thread
# and jemalloc without decay purging.
RESULTS ?= bench/results
PEER ?= ../shared/peers/torch_py_updates.py
BENCH_ARGS ?=
bench: build
	@mkdir -p $(RESULTS)
	$(BUILD)/bin/cdm_bench --benchmark_out=$(RESULTS)/latest.json --benchmark_out_format=json $(BENCH_ARGS)
	@rm -f $(RESULTS)/peer.txt
	@if [ -f $(PEER) ] && /usr/bin/python3 -c 'import torch' 2>/dev/null; then \
	  echo "peer: $(PEER) 17 6, 3 1"; \
	  for sizes in "17 6" "3 1"; do \
	    OPENBLAS_NUM_THREADS=1 MALLOC_CONF=dirty_decay_ms:-1,muzzy_decay_ms:-1 \
	    LD_PRELOAD=$$(ls /usr/lib/x86_64-linux-gnu/libjemalloc.so.2 2>/dev/null) \
	    /usr/bin/python3 $(PEER) $$sizes >> $(RESULTS)/peer.txt || exit 1; \
	  done; \
	fi
	$(CDM) bench-report --results $(RESULTS)/latest.json \
	  $$([ -f $(RESULTS)/peer.txt ] && echo --peer $(RESULTS)/peer.txt) --out $(RESULTS)/latest.md
	@cat $(RESULTS)/latest.md

clean:
	rm -rf $(BUILD)
