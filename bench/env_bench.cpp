// BM_EnvStep/<env>: environment steps per second through the time-limit
// wrapper, with random actions drawn outside the timed region's hot path.
// BM_RawMjStep/<env>: the physical limit of a MuJoCo task's step: the task's shared
// model, ctrl set from the same action pool, then frame_skip plain mj_step calls;
// episodes end where the task's do (time limit, Walker2d's fall) and restart from
// the task's reset state, so both benchmarks simulate the same kind of motion.

#include <benchmark/benchmark.h>

#include <mujoco/mujoco.h>

#include "cdm/core/random.h"
#include "envs/mujoco_env.h"
#include "envs/registry.h"
#include "envs/walker2d.h"

namespace {

std::vector<double> action_pool(const cdm::envs::EnvSpec& spec, int pool) {
  cdm::Rng rng(0);
  std::vector<double> actions(static_cast<size_t>(pool * spec.act_dim));
  for (int i = 0; i < pool; ++i)
    for (int j = 0; j < spec.act_dim; ++j)
      actions[static_cast<size_t>(i * spec.act_dim + j)] = rng.uniform(spec.act_low[j], spec.act_high[j]);
  return actions;
}

void BM_EnvStep(benchmark::State& state, const std::string& name) {
  auto env = cdm::envs::make_env(name);
  const auto& spec = env->spec();
  const int pool = 4096;
  const auto actions = action_pool(spec, pool);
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
BENCHMARK_CAPTURE(BM_EnvStep, reacher, std::string("reacher"));
BENCHMARK_CAPTURE(BM_EnvStep, half_cheetah, std::string("half_cheetah"));
BENCHMARK_CAPTURE(BM_EnvStep, walker2d, std::string("walker2d"));

// Whether a raw simulation has left the task's episode (Walker2d's healthy test;
// the other tasks end only at the time limit).
bool raw_episode_over(bool walker, const mjData* d) {
  return walker && !cdm::envs::Walker2d::is_healthy(d->qpos[1], d->qpos[2]);
}

void BM_RawMjStep(benchmark::State& state, const std::string& name) {
  auto env = cdm::envs::make_env(name);
  const auto* task = cdm::envs::find_mujoco_env(*env);
  if (!task) {
    state.SkipWithError("not a MuJoCo task");
    return;
  }
  const auto& spec = env->spec();
  const int pool = 4096;
  const auto actions = action_pool(spec, pool);
  std::vector<double> obs(static_cast<size_t>(spec.obs_dim));
  env->seed(0);
  env->reset_into(obs.data());
  const auto start = env->state();
  const mjModel* m = task->model();
  const auto d = cdm::envs::make_mj_data(m);
  const int nq = m->nq, nv = m->nv, nu = m->nu;
  // Episodes restart from the task's first start state, as the task's own reset
  // would (mj_resetData, state, mj_forward), after the same episode end.
  auto restart = [&] {
    mj_resetData(m, d.get());
    std::copy(start.begin(), start.begin() + nq, d->qpos);
    std::copy(start.begin() + nq, start.begin() + nq + nv, d->qvel);
    mj_forward(m, d.get());
  };
  restart();
  const int frame_skip = task->frame_skip();
  const int limit = spec.max_episode_steps;
  const bool walker = name == "walker2d";
  int i = 0, t = 0;
  for (auto _ : state) {
    const double* a = &actions[static_cast<size_t>(i * nu)];
    for (int j = 0; j < nu; ++j) d->ctrl[j] = a[j];
    for (int k = 0; k < frame_skip; ++k) mj_step(m, d.get());
    benchmark::DoNotOptimize(d->qpos);
    if (++t >= limit || raw_episode_over(walker, d.get())) {
      restart();
      t = 0;
    }
    i = (i + 1) & (pool - 1);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["steps_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_RawMjStep, reacher, std::string("reacher"));
BENCHMARK_CAPTURE(BM_RawMjStep, half_cheetah, std::string("half_cheetah"));
BENCHMARK_CAPTURE(BM_RawMjStep, walker2d, std::string("walker2d"));

}  // namespace
