// One full iteration of the `paper` preset (Appendix C.2: one iteration's env steps collected with
// the policy, 50 ensemble, 25 metric and 50 policy updates with H = 5 model rollouts, B = 256),
// for CDM and for the MBPO-like iteration: the same agent with the metric updates and the
// contraction term switched off. Their ratio is the overhead of CDM (the paper claims 1.23x).

#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <string>

#include "cdm/agents/agent.h"
#include "experiments/presets.h"

namespace {

using namespace cdm;

agents::TrainConfig iteration_config(const std::string& env, bool contraction) {
  agents::TrainConfig c;
  experiments::apply_preset(c, "paper", env);
  c.env.name = env;
  c.device = "cpu";
  c.steps = 100000000;
  // The warm-up only fills the buffer before the measured iterations; its length does not change
  // the work of an iteration.
  c.schedule.warmup_steps = 1000;
  if (!contraction) {
    c.schedule.metric_updates = 0;
    c.stability.beta_stab_init = 0.0;
  }
  return c;
}

void run_iterations(benchmark::State& state, const std::string& env, bool contraction) {
  at::set_num_threads(1);
  agents::Agent agent(iteration_config(env, contraction), torch::kCPU);
  // The first iteration holds the random warm-up and the first fit of every network.
  agent.iterate();
  for (auto _ : state) benchmark::DoNotOptimize(agent.iterate());
  state.counters["env_steps"] = static_cast<double>(agent.config().schedule.iteration_steps);
}

void BM_CdmIteration(benchmark::State& state, const std::string& env) { run_iterations(state, env, true); }
void BM_MbpoIteration(benchmark::State& state, const std::string& env) { run_iterations(state, env, false); }

BENCHMARK_CAPTURE(BM_CdmIteration, pendulum, std::string("pendulum"))->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_MbpoIteration, pendulum, std::string("pendulum"))->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_CdmIteration, half_cheetah, std::string("half_cheetah"))->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_MbpoIteration, half_cheetah, std::string("half_cheetah"))->Unit(benchmark::kSecond);

}  // namespace
