// BM_EnvStep/<env>: environment steps per second through the time-limit
// wrapper, with random actions drawn outside the timed region's hot path.

#include <benchmark/benchmark.h>

#include "cdm/core/random.h"
#include "envs/registry.h"

namespace {

void BM_EnvStep(benchmark::State& state, const std::string& name) {
  auto env = cdm::envs::make_env(name);
  const auto& spec = env->spec();
  cdm::Rng rng(0);
  const int pool = 4096;
  std::vector<double> actions(static_cast<size_t>(pool * spec.act_dim));
  for (int i = 0; i < pool; ++i)
    for (int j = 0; j < spec.act_dim; ++j)
      actions[static_cast<size_t>(i * spec.act_dim + j)] = rng.uniform(spec.act_low[j], spec.act_high[j]);
  std::vector<double> obs(static_cast<size_t>(spec.obs_dim));
  env->seed(0);
  env->reset_into(obs.data());
  int i = 0;
  for (auto _ : state) {
    const auto info = env->step_into(&actions[static_cast<size_t>(i * spec.act_dim)], obs.data());
    benchmark::DoNotOptimize(obs.data());
    if (info.terminated || info.truncated) env->reset_into(obs.data());
    i = (i + 1) & (pool - 1);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_EnvStep, pendulum, std::string("pendulum"));
BENCHMARK_CAPTURE(BM_EnvStep, cartpole_continuous, std::string("cartpole_continuous"));

}  // namespace
