// Gradient steps of the dynamics ensemble and the contraction metric, and the contraction
// energy of a batch of virtual displacements (B = 256, one thread).

#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <string>

#include "bench/bench_device.h"
#include "bench/contraction_setup.h"
#include "cdm/contraction/displacement.h"
#include "cdm/contraction/energy.h"
#include "cdm/contraction/metric_learner.h"
#include "cdm/contraction/stability.h"
#include "cdm/core/random.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/ensemble_trainer.h"
#include "cdm/models/gaussian_policy.h"
#include "cdm/nn/mlp.h"

namespace {

using namespace cdm;
using bench::ContractionSetup;
using bench::action_dim_for;
constexpr int64_t kModelBatch = bench::kContractionBatch;

// Paper sizes: K = 5, 3 × 256, batch norm, dropout 0.1.
void BM_EnsembleUpdate(benchmark::State& state) {
  at::set_num_threads(1);
  seed_torch(0);
  const int64_t n = state.range(0), m = state.range(1);
  models::DynamicsEnsembleConfig c;
  models::DynamicsEnsemble model(n, m, c);
  model->to(bench::device());
  models::EnsembleTrainer trainer(model, models::OptimizerConfig{});
  const auto on = torch::TensorOptions().device(bench::device());
  const auto obs = torch::randn({c.members, kModelBatch, n}, on), act = torch::randn({c.members, kModelBatch, m}, on);
  const auto next = obs + 0.1 * torch::randn({c.members, kModelBatch, n}, on);
  for (int i = 0; i < 5; ++i) trainer.step(obs, act, next);
  for (auto _ : state) {
    benchmark::DoNotOptimize(trainer.step(obs, act, next));
    bench::sync();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["updates_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                       benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnsembleUpdate)->Args({17, 6})->Args({3, 1})->Unit(benchmark::kMillisecond);


void BM_MetricUpdate(benchmark::State& state) {
  at::set_num_threads(1);
  const int64_t n = state.range(0);
  ContractionSetup s(n, action_dim_for(n));
  contraction::MetricLearner learner(s.metric, models::OptimizerConfig{}, contraction::ContractionLossConfig{},
                                     contraction::DisplacementConfig{});
  for (int i = 0; i < 3; ++i) learner.update(s.f, s.pi, s.x, s.u, s.tangents);
  for (auto _ : state) {
    benchmark::DoNotOptimize(learner.update(s.f, s.pi, s.x, s.u, s.tangents));
    bench::sync();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MetricUpdate)->Arg(3)->Arg(17)->Unit(benchmark::kMillisecond);

// The energies of one batch; "jvp" runs the forward-mode passes, "jvp_double_backward" the
// generic fallback for models without them.
void BM_ContractionEnergy(benchmark::State& state, const char* form) {
  at::set_num_threads(1);
  const int64_t n = state.range(0);
  ContractionSetup s(n, action_dim_for(n));
  contraction::DisplacementConfig c;
  const bool double_backward = std::string(form) == "jvp_double_backward";
  c.method = double_backward ? "jvp" : form;
  const contraction::Tangents tangents = double_backward ? contraction::Tangents{} : s.tangents;
  auto run = [&] {
    torch::NoGradGuard g;
    const auto xi = contraction::sample_displacements(s.x, c.sigma);
    const auto d = contraction::propagate(s.f, s.pi, s.x, s.u, xi, c, /*differentiable=*/false, tangents);
    return contraction::energies(s.metric, s.x, d, c.reduce).next.sum().item<double>();
  };
  for (int i = 0; i < 3; ++i) run();
  for (auto _ : state) benchmark::DoNotOptimize(run());
  state.SetItemsProcessed(state.iterations() * kModelBatch);
}
BENCHMARK_CAPTURE(BM_ContractionEnergy, fd, "finite_difference")->Arg(3)->Arg(17)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ContractionEnergy, jvp, "jvp")->Arg(3)->Arg(17)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ContractionEnergy, jvp_double_backward, "jvp_double_backward")
    ->Arg(3)
    ->Arg(17)
    ->Unit(benchmark::kMillisecond);

// The policy's stability term on the default stability batch (64 states) with its backward pass into
// the policy, as one SAC update adds it (model and metric frozen); "jvp" with the forward-mode passes.
void BM_StabilityTerm(benchmark::State& state, bool forward_mode) {
  at::set_num_threads(1);
  const int64_t n = state.range(0);
  ContractionSetup s(n, action_dim_for(n));
  const contraction::DisplacementConfig disp;
  const contraction::ContractionLossConfig loss;
  const auto x = s.x.slice(0, 0, 64), u = s.u.slice(0, 0, 64);
  auto run = [&] {
    nn::FrozenParameters frozen(*s.model);
    const auto term = contraction::policy_stability_term(s.metric, s.f, s.pi, x, u, disp, loss, 10.0,
                                                           forward_mode ? s.tangents : contraction::Tangents{});
    term.backward();
    return term.item<double>();
  };
  for (int i = 0; i < 3; ++i) run();
  for (auto _ : state) benchmark::DoNotOptimize(run());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK_CAPTURE(BM_StabilityTerm, jvp, true)->Arg(3)->Arg(17)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StabilityTerm, jvp_double_backward, false)->Arg(3)->Arg(17)->Unit(benchmark::kMillisecond);

}  // namespace
