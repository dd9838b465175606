// One full iteration of the `paper` preset (Appendix C.2: one iteration's env steps collected with
// the policy, 50 ensemble, 25 metric and 50 policy updates with H = 5 model rollouts, B = 256),
// for CDM and for the same parts without the metric and the contraction term
// (BM_CdmIterationPair times both alternately; "without": the runner, the SAC learner, the ensemble
// and the model rollouts of CDM, with no metric updates and β_stab = 0). Their ratio is the overhead
// of CDM's contraction machinery at the same schedule (the paper claims 1.23x against MBPO).
// Algorithms are made through the registry.

#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <chrono>
#include <string>
#include <vector>

#include "baselines/mbpo/mbpo.h"
#include "bench/bench_device.h"
#include "bench/gemm_floor.h"
#include "bench/smoke.h"
#include "cdm/core/config.h"
#include "baselines/pets/pets.h"
#include "cdm/agents/cdm_agent.h"
#include "experiments/algorithms.h"
#include "experiments/presets.h"
#include "cdm/nn/gemm.h"

namespace {

using namespace cdm;

agents::RunConfig iteration_config(const std::string& env, bool contraction) {
  auto c = experiments::make_run_config("cdm");
  c.env.name = env;
  experiments::apply_preset(c, "paper", env);
  c.device = bench::device_spec();
  c.steps = 100000000;
  auto& s = c.settings<agents::CdmSettings>();
  // The warm-up only fills the buffer before the measured iterations; its length does not change
  // the work of an iteration.
  s.schedule.warmup_steps = 1000;
  bench::shrink_for_smoke(c);
  if (!contraction) {
    s.schedule.metric_updates = 0;
    s.stability.beta_stab_init = 0.0;
  }
  return c;
}

// Both iterations alternately in one benchmark, each timed on its own (the order swapped every
// time): a slow spell of the machine falls on both alike, where two benchmarks run one after the
// other would give it to one of them (by more than the ratio's distance from its floor). The
// reported time is the pair's; the counters cdm_ms and no_metric_ms the mean of each iteration.
void BM_CdmIterationPair(benchmark::State& state, const std::string& env) {
  at::set_num_threads(1);
  const auto with = experiments::make_algorithm("cdm", iteration_config(env, true), bench::device());
  const auto without = experiments::make_algorithm("cdm", iteration_config(env, false), bench::device());
  // The first iteration holds the random warm-up and the first fit of every network.
  with->iterate();
  without->iterate();
  using clock = std::chrono::steady_clock;
  const auto timed = [](agents::Algorithm& agent) {
    const auto start = clock::now();
    benchmark::DoNotOptimize(agent.iterate());
    bench::sync();
    return std::chrono::duration<double, std::milli>(clock::now() - start).count();
  };
  double with_ms = 0.0, without_ms = 0.0;
  bool with_first = true;
  for (auto _ : state) {
    if (with_first) {
      with_ms += timed(*with);
      without_ms += timed(*without);
    } else {
      without_ms += timed(*without);
      with_ms += timed(*with);
    }
    with_first = !with_first;
  }
  state.counters["cdm_ms"] = benchmark::Counter(with_ms, benchmark::Counter::kAvgIterations);
  state.counters["no_metric_ms"] = benchmark::Counter(without_ms, benchmark::Counter::kAvgIterations);
  state.counters["env_steps"] =
      static_cast<double>(iteration_config(env, true).settings<agents::CdmSettings>().schedule.iteration_steps);
}

// At least 6 s (3 to 6 pairs): one iteration's time varies by a few per cent on this machine.
BENCHMARK_CAPTURE(BM_CdmIterationPair, pendulum, std::string("pendulum"))
    ->Unit(benchmark::kSecond)
    ->MinTime(bench::min_time(6));
BENCHMARK_CAPTURE(BM_CdmIterationPair, half_cheetah, std::string("half_cheetah"))
    ->Unit(benchmark::kSecond)
    ->MinTime(bench::min_time(6));

// The iterations' GEMM floors: the matrix products of one iteration after the first (recorded with
// nn::GemmRecorder; oneDNN's, so none on a GPU) replayed alone. Their ratio is the floor of the
// iteration ratio above, the ratio the two iterations would have if everything but their products
// took no time.
void iteration_floor(benchmark::State& state, const std::string& env, bool contraction) {
  at::set_num_threads(1);
  const auto config = iteration_config(env, contraction);
  const auto agent = experiments::make_algorithm("cdm", config, bench::device());
  agent->iterate();
  std::vector<nn::GemmCall> calls;
  {
    nn::GemmRecorder recorder;
    agent->iterate();
    calls = recorder.calls();
  }
  bench::replay_products(state, calls);
}
void BM_GemmRate_CdmIteration(benchmark::State& state, const std::string& env) { iteration_floor(state, env, true); }
void BM_GemmRate_CdmNoMetricIteration(benchmark::State& state, const std::string& env) {
  iteration_floor(state, env, false);
}
BENCHMARK_CAPTURE(BM_GemmRate_CdmIteration, pendulum, std::string("pendulum"))
    ->Name("BM_GemmRate/cdm_iteration/pendulum")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmRate_CdmNoMetricIteration, pendulum, std::string("pendulum"))
    ->Name("BM_GemmRate/cdm_no_metric_iteration/pendulum")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmRate_CdmIteration, half_cheetah, std::string("half_cheetah"))
    ->Name("BM_GemmRate/cdm_iteration/half_cheetah")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GemmRate_CdmNoMetricIteration, half_cheetah, std::string("half_cheetah"))
    ->Name("BM_GemmRate/cdm_no_metric_iteration/half_cheetah")
    ->Unit(benchmark::kMillisecond);


// MBPO at its published preset: one iteration after the 5,000-step random warm-up = one model
// training until early stopping, its 100,000 rollouts and the 250 × G SAC updates of 250 env steps.
void BM_MbpoIteration(benchmark::State& state, const std::string& env) {
  at::set_num_threads(1);
  auto c = experiments::make_run_config("mbpo");
  c.env.name = env;
  experiments::apply_preset(c, "paper", env);
  bench::shrink_for_smoke(c);
  c.device = bench::device_spec();
  c.steps = 100000000;
  const auto agent = experiments::make_algorithm("mbpo", c, bench::device());
  const auto& s = c.settings<baselines::MbpoSettings>();
  while (agent->env_steps() < s.schedule.warmup_steps) agent->iterate();
  for (auto _ : state) {
    benchmark::DoNotOptimize(agent->iterate());
    bench::sync();
  }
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
  bench::shrink_for_smoke(c);
  c.device = bench::device_spec();
  c.steps = 100000000;
  baselines::Pets pets(c, bench::device());
  const auto& s = c.settings<baselines::PetsSettings>();
  while (pets.env_steps() < s.schedule.warmup_steps) pets.iterate();
  std::vector<double> obs(static_cast<size_t>(pets.env_spec().obs_dim), 0.0);
  std::vector<double> action(static_cast<size_t>(pets.env_spec().act_dim));
  pets.runner().env().observe(obs.data());
  const int64_t before = pets.model_transitions();
  for (auto _ : state) {
    pets.plan(pets.planner(), obs.data(), action.data(), false);
    bench::sync();
  }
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

// Each algorithm as published (Table 3's comparison): wall time per 1,000 env steps of training —
// collection and every update of the schedule, evaluation left out — for SAC and CDM under the
// paper's protocol and MBPO at its published schedule (`paper` presets). It measures the first
// whole iterations after the warm-up that take at least 1,000 env steps (MBPO: 4 iterations of 250
// steps with a model fit each; CDM and SAC: one iteration of 10 episodes) and reports their time
// scaled to 1,000 steps. The warm-up is not timed. One measurement per benchmark: an MBPO
// measurement is minutes of CPU.
int64_t warmup_steps(agents::RunConfig& c) {
  for (const auto& [key, value] : config::values(c)) {
    if (key == "schedule.warmup_steps") return std::stoll(value);
  }
  return 0;
}

void BM_TrainSteps(benchmark::State& state, const std::string& algo, const std::string& env) {
  at::set_num_threads(1);
  auto c = experiments::make_run_config(algo);
  c.env.name = env;
  experiments::apply_preset(c, "paper", env);
  bench::shrink_for_smoke(c);
  c.device = bench::device_spec();
  c.steps = 100000000;
  const int64_t warmup = warmup_steps(c);
  const auto agent = experiments::make_algorithm(algo, c, bench::device());
  while (agent->env_steps() < warmup) agent->iterate();
  int64_t steps = 0;
  for (auto _ : state) {
    const int64_t before = agent->env_steps();
    const auto start = std::chrono::steady_clock::now();
    while (agent->env_steps() - before < bench::timed_steps(1000)) agent->iterate();
    bench::sync();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    steps = agent->env_steps() - before;
    state.SetIterationTime(seconds * 1000.0 / static_cast<double>(steps));
  }
  state.counters["env_steps_timed"] = static_cast<double>(steps);
}

BENCHMARK_CAPTURE(BM_TrainSteps, sac/pendulum, std::string("sac"), std::string("pendulum"))
    ->UseManualTime()->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_TrainSteps, mbpo/pendulum, std::string("mbpo"), std::string("pendulum"))
    ->UseManualTime()->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_TrainSteps, cdm/pendulum, std::string("cdm"), std::string("pendulum"))
    ->UseManualTime()->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_TrainSteps, sac/half_cheetah, std::string("sac"), std::string("half_cheetah"))
    ->UseManualTime()->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_TrainSteps, mbpo/half_cheetah, std::string("mbpo"), std::string("half_cheetah"))
    ->UseManualTime()->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_TrainSteps, cdm/half_cheetah, std::string("cdm"), std::string("half_cheetah"))
    ->UseManualTime()->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
