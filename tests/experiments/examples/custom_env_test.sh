#!/usr/bin/env bash
# Installs the built framework into a temporary prefix, builds experiments/examples/custom_env
# against it as a separate CMake project (find_package(cdm)), and runs it: a user's own
# environment trained with CDM and SAC through the library API.
# Usage: custom_env_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/lib/cmake/cdm/cdmConfig.cmake"
test -f "$work/prefix/include/cdm/agents/algorithm.h"
test -x "$work/prefix/bin/cdm"
launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$src/experiments/examples/custom_env" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" \
  "${launcher[@]}" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" -j 2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/build/custom_env" "$work/runs" 800 | tee "$work/out.txt"
grep -q "^cdm point_mass: final evaluation" "$work/out.txt"
grep -q "^sac point_mass: final evaluation" "$work/out.txt"
test -f "$work/runs/cdm/metrics.csv"
test -f "$work/runs/sac/checkpoints/latest.pt"
# The installed program sees the same registry.
"$work/prefix/bin/cdm" algos | grep -q "^sac"
echo "custom_env: installed, built and trained"
