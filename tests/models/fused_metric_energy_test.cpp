#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/fused_metric_energy.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/mlp.h"

using namespace cdm;
using models::ContractionMetric;
using models::ContractionMetricConfig;

namespace {

struct Inputs {
  torch::Tensor x, xi, next, delta;
};

Inputs random_inputs(int64_t n, int64_t B, int64_t K, torch::Dtype dtype) {
  const auto o = torch::TensorOptions().dtype(dtype);
  return {torch::randn({B, n}, o), 0.1 * torch::randn({B, n}, o), torch::randn({K, B, n}, o),
          0.1 * torch::randn({K, B, n}, o)};
}

// Σ a·now + Σ b·next + Σ c·factor with fixed random weights: every output reaches the gradients.
torch::Tensor probe(const models::MetricEnergies& e) {
  torch::manual_seed(99);
  const auto weights = [&](const torch::Tensor& t) {
    return torch::randn(t.sizes(), torch::kDouble).to(t.scalar_type());  // the same numbers in either dtype
  };
  return (weights(e.now) * e.now).sum() + (weights(e.next) * e.next).sum() +
         (weights(e.factor_now) * e.factor_now).sum();
}

void expect_close(const torch::Tensor& got, const torch::Tensor& want, const std::string& what) {
  ASSERT_TRUE(got.defined()) << what;
  ASSERT_EQ(got.sizes(), want.sizes()) << what;
  const double err = (got.to(torch::kDouble) - want.to(torch::kDouble)).abs().max().item<double>();
  const double scale = want.abs().max().item<double>();
  EXPECT_LT(err, 2e-5 * (1.0 + scale)) << what << ": " << err << " at scale " << scale;
}

// The metric in float32 (the fused kernel) against a double copy of it (tensor operations), in values
// and in the gradients of every input and parameter.
void compare_with_tensor_operations(int64_t n, const ContractionMetricConfig& c, double state_scale) {
  seed_torch(static_cast<uint64_t>(n));
  ContractionMetric metric(n, c);
  metric->set_input_normalization(torch::randn({n}), torch::rand({n}) + 0.5);
  ContractionMetric reference(n, c);
  nn::copy_parameters(*metric, *reference);
  reference->to(torch::kDouble);
  auto in = random_inputs(n, 7, 2, torch::kFloat);
  in.x = in.x * state_scale;
  in.next = in.next * state_scale;
  std::vector<torch::Tensor> f{in.x, in.xi, in.next, in.delta}, d;
  for (auto& t : f) {
    d.push_back(t.to(torch::kDouble).requires_grad_(true));
    t.requires_grad_(true);
  }
  models::MetricEnergies got;
  {
    nn::GemmRecorder recorder;
    got = metric->energies(f[0], f[1], f[2], f[3]);
    if (nn::gemm_backend() == nn::GemmBackend::onednn) {
      // The fused pass: one product per layer over the states and next states stacked (7 + 14 rows).
      ASSERT_EQ(recorder.calls().size(), static_cast<size_t>(c.layers + 1));
      for (const auto& call : recorder.calls()) EXPECT_EQ(call.m, 21);
    }
  }
  const auto want = reference->energies(d[0], d[1], d[2], d[3]);
  const std::string at = "n=" + std::to_string(n) + " bound=" + std::to_string(c.max_eigenvalue);
  expect_close(got.now, want.now, at + " now");
  expect_close(got.next, want.next, at + " next");
  expect_close(got.factor_now, want.factor_now, at + " factor");
  probe(got).backward();
  probe(want).backward();
  const char* names[] = {"x", "xi", "next", "delta"};
  for (size_t i = 0; i < f.size(); ++i) expect_close(f[i].grad(), d[i].grad(), at + " d/d" + names[i]);
  const auto p = metric->parameters(), q = reference->parameters();
  ASSERT_EQ(p.size(), q.size());
  for (size_t i = 0; i < p.size(); ++i) expect_close(p[i].grad(), q[i].grad(), at + " parameter " + std::to_string(i));
}

}  // namespace

TEST(FusedMetricEnergy, EqualsTheTensorOperationsInValuesAndGradients) {
  for (const int64_t n : {1, 3, 6}) {
    ContractionMetricConfig c;
    c.hidden = 16;
    compare_with_tensor_operations(n, c, 1.0);  // the bound inactive (‖L‖²_F below m̄ − ε)
    c.max_eigenvalue = 0.05;
    compare_with_tensor_operations(n, c, 1.0);  // the bound active on every state
    c.max_eigenvalue = 0.0;
    c.layers = 1;
    compare_with_tensor_operations(n, c, 30.0);  // unbounded; softplus above its threshold
  }
}

TEST(FusedMetricEnergy, SendsGradientsOnlyWhereTheyAreRecorded) {
  // The stability term's case: frozen metric, gradients into the next states and their displacements.
  seed_torch(5);
  ContractionMetricConfig c;
  c.hidden = 16;
  ContractionMetric metric(3, c), reference(3, c);
  nn::copy_parameters(*metric, *reference);
  reference->to(torch::kDouble);
  const auto in = random_inputs(3, 5, 1, torch::kFloat);
  const auto next = in.next.clone().requires_grad_(true), delta = in.delta.clone().requires_grad_(true);
  const auto next_d = in.next.to(torch::kDouble).requires_grad_(true);
  const auto delta_d = in.delta.to(torch::kDouble).requires_grad_(true);
  {
    nn::FrozenParameters frozen(*metric), frozen_reference(*reference);
    const auto got = metric->energies(in.x, in.xi, next, delta);
    const auto want = reference->energies(in.x.to(torch::kDouble), in.xi.to(torch::kDouble), next_d, delta_d);
    EXPECT_FALSE(got.now.requires_grad());
    (got.next.sum() + got.now.sum()).backward();
    want.next.sum().backward();
  }
  expect_close(next.grad(), next_d.grad(), "d/dnext");
  expect_close(delta.grad(), delta_d.grad(), "d/ddelta");
  for (const auto& p : metric->parameters()) EXPECT_FALSE(p.grad().defined());
}

TEST(FusedMetricEnergy, NotFiniteStatesGiveNotFiniteEnergies) {
  seed_torch(6);
  ContractionMetric metric(3, ContractionMetricConfig{});
  auto in = random_inputs(3, 4, 1, torch::kFloat);
  in.next[0][2][1] = std::numeric_limits<float>::quiet_NaN();
  in.x[1][0] = std::numeric_limits<float>::infinity();
  const auto e = metric->energies(in.x, in.xi, in.next, in.delta);
  EXPECT_TRUE(std::isnan(e.next[0][2].item<float>()));
  EXPECT_FALSE(std::isfinite(e.now[1].item<float>()));
  EXPECT_TRUE(torch::isfinite(e.now.narrow(0, 2, 2)).all().item<bool>());
}

TEST(FusedMetricEnergy, RefusesWhatItDoesNotTakeAndSecondOrderGradients) {
  seed_torch(7);
  ContractionMetricConfig c;
  c.hidden = 8;
  ContractionMetric metric(3, c);
  models::MetricEnergyLayers layers;
  for (const auto& child : metric->named_parameters()) {
    (child.key().find("weight") != std::string::npos ? layers.weight : layers.bias).push_back(child.value());
  }
  layers.in_mean = metric->in_mean;
  layers.in_std = metric->in_std;
  const auto in = random_inputs(3, 4, 1, torch::kFloat);
  const auto next = in.next[0], delta = in.delta[0];
  EXPECT_TRUE(models::fused_metric_energy_supported(layers, in.x, in.xi, next, delta));
  EXPECT_FALSE(models::fused_metric_energy_supported(layers, in.x.to(torch::kDouble), in.xi, next, delta));
  EXPECT_FALSE(models::fused_metric_energy_supported(layers, in.x, in.xi.narrow(0, 0, 3), next, delta));
  EXPECT_FALSE(models::fused_metric_energy_supported(layers, in.x, in.xi, in.next, in.delta));  // [K, B, n]
  auto narrow_out = layers;
  narrow_out.weight.back() = narrow_out.weight.back().narrow(0, 0, 5);
  narrow_out.bias.back() = narrow_out.bias.back().narrow(0, 0, 5);
  EXPECT_FALSE(models::fused_metric_energy_supported(narrow_out, in.x, in.xi, next, delta));
  EXPECT_THROW(models::fused_metric_energy(layers, in.x, in.xi, in.next, in.delta), cdm::Error);

  const auto e = models::fused_metric_energy(layers, in.x, in.xi, next, delta);
  ASSERT_TRUE(e.now.requires_grad());
  const auto g = torch::autograd::grad({e.now.sum()}, {layers.weight[0]}, {}, /*retain_graph=*/true,
                                       /*create_graph=*/false)[0];
  EXPECT_TRUE(torch::isfinite(g).all().item<bool>());
  EXPECT_THROW(torch::autograd::grad({e.now.sum()}, {layers.weight[0]}, {}, /*retain_graph=*/true,
                                     /*create_graph=*/true),
               std::exception);
}
