#include "bench/contraction_setup.h"

#include "bench/bench_device.h"
#include "cdm/core/random.h"

namespace cdm::bench {

ContractionSetup::ContractionSetup(int64_t n, int64_t m) {
  seed_torch(1);
  model = models::DynamicsEnsemble(n, m, models::DynamicsEnsembleConfig{});
  model->eval();
  models::GaussianPolicyOptions po;
  po.obs_dim = n;
  po.act_dim = m;
  policy = models::GaussianPolicy(po);
  metric = models::ContractionMetric(n, models::ContractionMetricConfig{});
  model->to(device());
  policy->to(device());
  metric->to(device());
  f = [this](const torch::Tensor& a, const torch::Tensor& b) { return model->predict_members(a, b); };
  pi = [this](const torch::Tensor& a) { return policy->mean_action(a); };
  tangents.f = [this](const torch::Tensor& a, const torch::Tensor& b, const torch::Tensor& da,
                      const torch::Tensor& db) { return model->predict_members_tangent(a, b, da, db); };
  tangents.controller = [this](const torch::Tensor& a, const torch::Tensor& da) {
    return policy->mean_action_tangent(a, da);
  };
  // The default reduction (weighted) is the energy of the combined model, as the CDM agent builds it.
  const auto weights = [this] { return model->weights(); };
  f = contraction::combined_dynamics(f, weights);
  tangents.f = contraction::combined_tangent(tangents.f, weights);
  const auto on = torch::TensorOptions().device(device());
  x = torch::randn({kContractionBatch, n}, on);
  u = torch::rand({kContractionBatch, m}, on) * 2 - 1;
}

int64_t action_dim_for(int64_t n) { return n == 3 ? 1 : n == 4 ? 1 : 6; }

}  // namespace cdm::bench
