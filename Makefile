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

bench: build
	$(BUILD)/bin/cdm_bench

clean:
	rm -rf $(BUILD)
