// Gradient steps of the dynamics ensemble and the contraction metric, and the contraction
// energy of a batch of virtual displacements (B = 256, one thread).

#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "cdm/contraction/displacement.h"
#include "cdm/contraction/energy.h"
#include "cdm/contraction/metric_learner.h"
#include "cdm/core/random.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/ensemble_trainer.h"
#include "cdm/models/gaussian_policy.h"

namespace {

using namespace cdm;
constexpr int64_t kBatch = 256;

// Paper sizes: K = 5, 3 × 256, batch norm, dropout 0.1.
void BM_EnsembleUpdate(benchmark::State& state) {
  at::set_num_threads(1);
  seed_torch(0);
  const int64_t n = state.range(0), m = state.range(1);
  models::DynamicsEnsembleConfig c;
  models::DynamicsEnsemble model(n, m, c);
  models::EnsembleTrainer trainer(model, models::OptimizerConfig{});
  const auto obs = torch::randn({c.members, kBatch, n}), act = torch::randn({c.members, kBatch, m});
  const auto next = obs + 0.1 * torch::randn({c.members, kBatch, n});
  for (int i = 0; i < 5; ++i) trainer.step(obs, act, next);
  for (auto _ : state) benchmark::DoNotOptimize(trainer.step(obs, act, next));
  state.SetItemsProcessed(state.iterations());
  state.counters["updates_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                       benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EnsembleUpdate)->Args({17, 6})->Args({3, 1})->Unit(benchmark::kMillisecond);

struct ContractionSetup {
  models::DynamicsEnsemble model{nullptr};
  models::GaussianPolicy policy{nullptr};
  models::ContractionMetric metric{nullptr};
  contraction::Dynamics f;
  contraction::Controller pi;
  torch::Tensor x, u;

  ContractionSetup(int64_t n, int64_t m) {
    seed_torch(1);
    model = models::DynamicsEnsemble(n, m, models::DynamicsEnsembleConfig{});
    model->eval();
    policy = models::GaussianPolicy(models::GaussianPolicyOptions{n, m});
    metric = models::ContractionMetric(n, models::ContractionMetricConfig{});
    f = [this](const torch::Tensor& a, const torch::Tensor& b) { return model->predict_members(a, b); };
    pi = [this](const torch::Tensor& a) { return policy->mean_action(a); };
    x = torch::randn({kBatch, n});
    u = torch::rand({kBatch, m}) * 2 - 1;
  }
};

int64_t action_dim_for(int64_t n) { return n == 3 ? 1 : n == 4 ? 1 : 6; }

void BM_MetricUpdate(benchmark::State& state) {
  at::set_num_threads(1);
  const int64_t n = state.range(0);
  ContractionSetup s(n, action_dim_for(n));
  contraction::MetricLearner learner(s.metric, models::OptimizerConfig{}, contraction::ContractionLossConfig{},
                                     contraction::DisplacementConfig{});
  for (int i = 0; i < 3; ++i) learner.update(s.f, s.pi, s.x, s.u);
  for (auto _ : state) benchmark::DoNotOptimize(learner.update(s.f, s.pi, s.x, s.u));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MetricUpdate)->Arg(3)->Arg(17)->Unit(benchmark::kMillisecond);

void BM_ContractionEnergy(benchmark::State& state, const char* form) {
  at::set_num_threads(1);
  const int64_t n = state.range(0);
  ContractionSetup s(n, action_dim_for(n));
  contraction::DisplacementConfig c;
  c.form = form;
  auto run = [&] {
    torch::NoGradGuard g;
    const auto xi = contraction::sample_displacements(s.x, c.sigma);
    const auto d = contraction::propagate(s.f, s.pi, s.x, s.u, xi, c, /*differentiable=*/false);
    return contraction::energies(s.metric, s.x, d, c.reduce).next.sum().item<double>();
  };
  for (int i = 0; i < 3; ++i) run();
  for (auto _ : state) benchmark::DoNotOptimize(run());
  state.SetItemsProcessed(state.iterations() * kBatch);
}
BENCHMARK_CAPTURE(BM_ContractionEnergy, fd, "finite_difference")->Arg(3)->Arg(17)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ContractionEnergy, jvp, "jvp")->Arg(3)->Arg(17)->Unit(benchmark::kMillisecond);

}  // namespace
