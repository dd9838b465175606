// One full iteration of the `paper` preset (Appendix C.2: one iteration's env steps collected with
// the policy, 50 ensemble, 25 metric and 50 policy updates with H = 5 model rollouts, B = 256),
// for CDM and for the same parts without the metric and the contraction term
// (BM_CdmNoMetricIteration: the runner, the SAC learner, the ensemble and the model rollouts of
// CDM, with no metric updates and β_stab = 0). Their ratio is the overhead of CDM's contraction
// machinery at the same schedule (the paper claims 1.23x against MBPO). Algorithms are made
// through the registry.

#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <string>
#include <vector>

#include "baselines/mbpo/mbpo.h"
#include "baselines/pets/pets.h"
#include "cdm/agents/cdm_agent.h"
#include "experiments/algorithms.h"
#include "experiments/presets.h"

namespace {

using namespace cdm;

agents::RunConfig iteration_config(const std::string& env, bool contraction) {
  auto c = experiments::make_run_config("cdm");
  c.env.name = env;
  experiments::apply_preset(c, "paper", env);
  c.device = "cpu";
  c.steps = 100000000;
  auto& s = c.settings<agents::CdmSettings>();
  // The warm-up only fills the buffer before the measured iterations; its length does not change
  // the work of an iteration.
  s.schedule.warmup_steps = 1000;
  if (!contraction) {
    s.schedule.metric_updates = 0;
    s.stability.beta_stab_init = 0.0;
  }
  return c;
}

void run_iterations(benchmark::State& state, const std::string& env, bool contraction) {
  at::set_num_threads(1);
  const auto config = iteration_config(env, contraction);
  const auto agent = experiments::make_algorithm("cdm", config, torch::kCPU);
  // The first iteration holds the random warm-up and the first fit of every network.
  agent->iterate();
  for (auto _ : state) benchmark::DoNotOptimize(agent->iterate());
  state.counters["env_steps"] = static_cast<double>(config.settings<agents::CdmSettings>().schedule.iteration_steps);
}

void BM_CdmIteration(benchmark::State& state, const std::string& env) { run_iterations(state, env, true); }
void BM_CdmNoMetricIteration(benchmark::State& state, const std::string& env) { run_iterations(state, env, false); }

BENCHMARK_CAPTURE(BM_CdmIteration, pendulum, std::string("pendulum"))->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_CdmNoMetricIteration, pendulum, std::string("pendulum"))->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_CdmIteration, half_cheetah, std::string("half_cheetah"))->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_CdmNoMetricIteration, half_cheetah, std::string("half_cheetah"))->Unit(benchmark::kSecond);


// MBPO at its published preset: one iteration after the 5,000-step random warm-up = one model
// training until early stopping, its 100,000 rollouts and the 250 × G SAC updates of 250 env steps.
void BM_MbpoIteration(benchmark::State& state, const std::string& env) {
  at::set_num_threads(1);
  auto c = experiments::make_run_config("mbpo");
  c.env.name = env;
  experiments::apply_preset(c, "paper", env);
  c.device = "cpu";
  c.steps = 100000000;
  const auto agent = experiments::make_algorithm("mbpo", c, torch::kCPU);
  const auto& s = c.settings<baselines::MbpoSettings>();
  while (agent->env_steps() < s.schedule.warmup_steps) agent->iterate();
  for (auto _ : state) benchmark::DoNotOptimize(agent->iterate());
  state.counters["env_steps"] = static_cast<double>(s.schedule.iteration_steps);
  state.counters["sac_updates"] = static_cast<double>(s.schedule.iteration_steps * s.schedule.updates_per_step);
}

// PETS at its published preset: one planned action (5 CEM rounds × 350 sequences × 20 particles ×
// horizon 15 = 525,000 model transitions on cartpole) after a model fit on the random trial.
void BM_PetsPlan(benchmark::State& state, const std::string& env) {
  at::set_num_threads(1);
  auto c = experiments::make_run_config("pets");
  c.env.name = env;
  experiments::apply_preset(c, "paper", env);
  c.device = "cpu";
  c.steps = 100000000;
  baselines::Pets pets(c, torch::kCPU);
  const auto& s = c.settings<baselines::PetsSettings>();
  while (pets.env_steps() < s.schedule.warmup_steps) pets.iterate();
  std::vector<double> obs(static_cast<size_t>(pets.env_spec().obs_dim), 0.0);
  std::vector<double> action(static_cast<size_t>(pets.env_spec().act_dim));
  pets.runner().env().observe(obs.data());
  const int64_t before = pets.model_transitions();
  for (auto _ : state) pets.plan(pets.planner(), obs.data(), action.data(), false);
  state.counters["model_transitions_per_s"] = benchmark::Counter(
      static_cast<double>(pets.model_transitions() - before), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_MbpoIteration, pendulum, std::string("pendulum"))->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_MbpoIteration, half_cheetah, std::string("half_cheetah"))
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_PetsPlan, cartpole_continuous, std::string("cartpole_continuous"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PetsPlan, half_cheetah, std::string("half_cheetah"))->Unit(benchmark::kMillisecond);

}  // namespace
