// BM_SacUpdate/<n>/<m>: one SAC update (critic, actor, temperature, targets) with the paper's
// networks (policy and twin Q 2 × 256), B = 256, one thread (on `--device`).
// BM_PolicyAct/<n>/<m>/<reused>: one stochastic action for one observation, as the collection loop
// asks for it: with the policy's reused buffers (1) or through the batched tensor path (0).
// BM_ReplayInsert: one transition into a 1M-row replay buffer (obs 17, act 6).
// BM_ReplaySample/<B>: one uniform minibatch from a filled buffer (obs 17, act 6).

#include <benchmark/benchmark.h>

#include <ATen/Parallel.h>
#include <algorithm>
#include <vector>
#include <torch/torch.h>

#include "bench/bench_device.h"
#include "cdm/agents/sac.h"
#include "cdm/core/random.h"
#include "cdm/data/replay_buffer.h"
#include "cdm/models/gaussian_policy.h"

namespace {

void BM_SacUpdate(benchmark::State& state) {
  at::set_num_threads(1);
  const int64_t n = state.range(0), m = state.range(1), b = 256;
  cdm::seed_torch(0);
  const cdm::agents::SacConfig cfg;
  cdm::agents::SacLearner learner(n, m, {}, {}, cfg, cdm::bench::device());
  const auto on = torch::TensorOptions().device(cdm::bench::device());
  cdm::data::Batch batch;
  batch.obs = torch::randn({b, n}, on);
  batch.act = torch::rand({b, m}, on) * 2 - 1;
  batch.reward = torch::randn({b}, on);
  batch.next_obs = torch::randn({b, n}, on);
  batch.terminated = torch::zeros({b}, on);
  for (int i = 0; i < 20; ++i) learner.update(batch);
  for (auto _ : state) {
    const auto stats = learner.update(batch);
    benchmark::DoNotOptimize(stats.q_loss.data_ptr());
    cdm::bench::sync();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * b), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SacUpdate)->Args({17, 6})->Args({3, 1})->ArgNames({"n", "m"})->Unit(benchmark::kMillisecond);

void BM_ReplayInsert(benchmark::State& state) {
  const int64_t n = 17, m = 6;
  cdm::data::ReplayBuffer buffer(n, m);
  cdm::Rng rng(0);
  std::vector<double> obs(n), act(m), next(n);
  for (auto& x : obs) x = rng.normal();
  for (auto& x : act) x = rng.uniform(-1, 1);
  for (auto& x : next) x = rng.normal();
  for (int i = 0; i < 1000; ++i) buffer.add(obs.data(), act.data(), 0.5, next.data(), false);
  for (auto _ : state) {
    buffer.add(obs.data(), act.data(), 0.5, next.data(), false);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ReplayInsert);

void BM_PolicyAct(benchmark::State& state) {
  at::set_num_threads(1);
  const int64_t n = state.range(0), m = state.range(1);
  const bool reused = state.range(2) != 0;
  cdm::seed_torch(0);
  cdm::models::GaussianPolicyOptions o;
  o.obs_dim = n;
  o.act_dim = m;
  cdm::models::GaussianPolicy policy(o);
  std::vector<double> obs(static_cast<size_t>(n), 0.5), action(static_cast<size_t>(m));
  for (auto _ : state) {
    if (reused) {
      policy->act_into(obs.data(), action.data(), /*deterministic=*/false);
    } else {
      torch::NoGradGuard no_grad;
      const auto row = torch::from_blob(obs.data(), {1, n}, torch::kDouble).to(torch::kFloat);
      const auto a = policy->sample(row).action.to(torch::kDouble).contiguous();
      std::copy_n(a.data_ptr<double>(), m, action.data());
    }
    benchmark::DoNotOptimize(action.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PolicyAct)->Args({17, 6, 1})->Args({17, 6, 0})->Unit(benchmark::kMicrosecond);

void BM_ReplaySample(benchmark::State& state) {
  const int64_t n = 17, m = 6, b = state.range(0);
  cdm::data::ReplayBuffer buffer(n, m, 100000);
  cdm::Rng rng(0);
  std::vector<double> obs(n), act(m);
  for (int i = 0; i < 100000; ++i) {
    for (auto& x : obs) x = rng.normal();
    for (auto& x : act) x = rng.uniform(-1, 1);
    buffer.add(obs.data(), act.data(), rng.normal(), obs.data(), false);
  }
  for (auto _ : state) {
    const auto batch = buffer.sample(b, rng);
    benchmark::DoNotOptimize(batch.obs.data_ptr());
  }
  state.SetItemsProcessed(state.iterations() * b);
}
BENCHMARK(BM_ReplaySample)->Arg(256)->Unit(benchmark::kMicrosecond);

}  // namespace
