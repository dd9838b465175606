#include "bench/gemm_floor.h"

namespace cdm::bench {

void replay_products(benchmark::State& state, const std::vector<nn::GemmCall>& calls) {
  nn::GemmReplay replay(calls);
  replay.run();
  for (auto _ : state) {
    replay.run();
    benchmark::ClobberMemory();
  }
  set_flop_counters(state, nn::total_flops(calls));
}

void set_flop_counters(benchmark::State& state, double flops) {
  state.counters["flops"] = flops;
  state.counters["GFLOP_per_s"] =
      benchmark::Counter(flops * static_cast<double>(state.iterations()) * 1e-9, benchmark::Counter::kIsRate);
}

}  // namespace cdm::bench
