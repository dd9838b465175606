#pragma once
// A GEMM floor: the matrix products that some work made (recorded with nn::GemmRecorder) run again
// with the same shapes, layouts and oneDNN kernels and nothing around them. The time it takes is
// what that work cannot go below at these kernels' speed.

#include <vector>

#include <benchmark/benchmark.h>

#include "cdm/nn/gemm.h"

namespace cdm::bench {

// The benchmark's timed loop: one replay of `calls` per iteration. Counters: flops (per replay) and
// GFLOP/s.
void replay_products(benchmark::State& state, const std::vector<nn::GemmCall>& calls);
// The counters flops (per iteration) and GFLOP/s of a benchmark whose iterations make `flops`.
void set_flop_counters(benchmark::State& state, double flops);

}  // namespace cdm::bench
