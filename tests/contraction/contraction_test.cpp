#include <cmath>

#include <gtest/gtest.h>

#include "cdm/contraction/displacement.h"
#include "cdm/contraction/energy.h"
#include "cdm/contraction/losses.h"
#include "cdm/contraction/metric_learner.h"
#include "cdm/contraction/stability.h"
#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/gaussian_policy.h"
#include "tests/support/gradcheck.h"

using namespace cdm;
using namespace cdm::contraction;

namespace {

// x' = A x + B u as a one-member "ensemble".
Dynamics linear_system(const torch::Tensor& A, const torch::Tensor& B) {
  return [A, B](const torch::Tensor& x, const torch::Tensor& u) {
    return (torch::matmul(x, A.t()) + torch::matmul(u, B.t())).unsqueeze(0);
  };
}

DisplacementConfig disp(const std::string& form, const std::string& loop, double sigma = 0.01) {
  DisplacementConfig c;
  c.method = form;
  c.loop = loop;
  c.sigma = sigma;
  return c;
}

// The contraction hinge of a system under a metric, on fresh states.
double hinge_of(models::ContractionMetric& metric, const Dynamics& f, int64_t n, double beta) {
  torch::NoGradGuard g;
  const auto x = torch::rand({4096, n}) * 2 - 1;
  const auto u = torch::zeros({4096, 1});
  const auto c = disp("finite_difference", "open");
  const auto d = propagate(f, nullptr, x, u, sample_displacements(x, c.sigma), c, false);
  const auto e = energies(metric, x, d, "mean");
  return contraction_loss(e.now, e.next, 0.95, beta, "ratio").item<double>();
}

models::ContractionMetric identity_metric(int64_t n) {
  models::ContractionMetricConfig c;
  c.fixed_identity = true;
  return models::ContractionMetric(n, c);
}

// A double-precision ensemble (evaluation mode) closed by a small policy, with its forward-mode passes.
struct ClosedLoopModel {
  models::DynamicsEnsemble model{4, 2, models::DynamicsEnsembleConfig{}};
  models::GaussianPolicy policy{models::GaussianPolicyOptions{4, 2, {32, 32}, -20.0, 2.0, {}, {}}};
  Dynamics f;
  Controller pi;
  Tangents tangents;

  ClosedLoopModel() {
    model->to(torch::kDouble);
    policy->to(torch::kDouble);
    model->eval();
    f = [this](const torch::Tensor& x, const torch::Tensor& u) { return model->predict_members(x, u); };
    pi = [this](const torch::Tensor& x) { return policy->mean_action(x); };
    tangents.f = [this](const torch::Tensor& x, const torch::Tensor& u, const torch::Tensor& dx,
                        const torch::Tensor& du) { return model->predict_members_tangent(x, u, dx, du); };
    tangents.controller = [this](const torch::Tensor& x, const torch::Tensor& dx) {
      return policy->mean_action_tangent(x, dx);
    };
  }
};

}  // namespace

TEST(Displacement, JvpEqualsFiniteDifferencesInDoubleAsSigmaShrinks) {
  seed_torch(0);
  const ClosedLoopModel loop_model;
  const auto& f = loop_model.f;
  const auto& pi = loop_model.pi;
  const auto x = torch::randn({64, 4}, torch::kDouble);
  const auto u = torch::rand({64, 2}, torch::kDouble) * 2 - 1;
  const auto dir = torch::randn({64, 4}, torch::kDouble);
  for (const std::string loop : {"open", "closed"}) {
    std::vector<double> errors;
    for (const double sigma : {1e-3, 1e-4, 1e-5}) {
      const auto xi = dir * sigma;
      const auto fd = propagate(f, pi, x, u, xi, disp("finite_difference", loop, sigma), false).delta_next;
      const auto jv = propagate(f, pi, x, u, xi, disp("jvp", loop, sigma), false).delta_next;
      errors.push_back(((fd - jv).norm() / jv.norm()).item<double>());
    }
    // Tolerance: relative error ≤ 1e-4 at σ = 1e-5 (the finite difference is first-order accurate).
    EXPECT_LT(errors.back(), 1e-4) << loop;
    EXPECT_LT(errors[2], errors[0]) << loop;
  }
}

TEST(Displacement, ForwardModeTangentsEqualTheDoubleBackwardJvp) {
  seed_torch(2);
  ClosedLoopModel loop_model;
  const auto& f = loop_model.f;
  const auto& pi = loop_model.pi;
  const auto& tangents = loop_model.tangents;
  auto& policy = loop_model.policy;
  const auto x = torch::randn({32, 4}, torch::kDouble);
  const auto u = torch::rand({32, 2}, torch::kDouble) * 2 - 1;
  const auto xi = torch::randn({32, 4}, torch::kDouble) * 0.01;
  auto policy_grads = [&](const Displacements& d) {
    for (auto& p : policy->parameters()) p.mutable_grad() = torch::Tensor();
    (d.delta_next.square().sum() + d.next_state.sin().sum()).backward();
    std::vector<torch::Tensor> g;
    for (const auto& p : policy->parameters()) g.push_back(p.grad().clone());
    return g;
  };
  for (const std::string loop : {"open", "closed"}) {
    const auto c = disp("jvp", loop);
    const auto fwd = propagate(f, pi, x, u, xi, c, false, tangents);
    const auto dbl = propagate(f, pi, x, u, xi, c, false);
    EXPECT_FALSE(fwd.delta_next.requires_grad());
    EXPECT_TRUE(torch::allclose(fwd.next_state, dbl.next_state, 0, 1e-12)) << loop;
    EXPECT_LT((fwd.delta_next - dbl.delta_next).abs().max().item<double>(), 1e-12) << loop;
    if (loop == "closed") {
      // The same gradients into the policy.
      const auto g1 = policy_grads(propagate(f, pi, x, u, xi, c, true, tangents));
      const auto g2 = policy_grads(propagate(f, pi, x, u, xi, c, true));
      for (size_t i = 0; i < g1.size(); ++i) EXPECT_TRUE(torch::allclose(g1[i], g2[i], 1e-9, 1e-12)) << i;
    }
  }
  // Without the controller's tangent the closed loop falls back to double backward.
  Tangents model_only;
  model_only.f = tangents.f;
  const auto c = disp("jvp", "closed");
  EXPECT_TRUE(torch::allclose(propagate(f, pi, x, u, xi, c, false, model_only).delta_next,
                              propagate(f, pi, x, u, xi, c, false).delta_next, 0, 1e-12));
}

TEST(Displacement, Float32FiniteDifferenceErrorIsMeasured) {
  seed_torch(1);
  models::DynamicsEnsemble model(6, 2, models::DynamicsEnsembleConfig{});
  models::GaussianPolicy policy(models::GaussianPolicyOptions{6, 2, {32, 32}, -20.0, 2.0, {}, {}});
  model->eval();
  Dynamics f = [&](const torch::Tensor& x, const torch::Tensor& u) { return model->predict_members(x, u); };
  Controller pi = [&](const torch::Tensor& x) { return policy->mean_action(x); };
  const auto x = torch::randn({256, 6}), u = torch::rand({256, 2}) * 2 - 1;
  const auto xi = sample_displacements(x, 0.01);
  const auto fd32 = propagate(f, pi, x, u, xi, disp("finite_difference", "closed"), false).delta_next;
  const auto jvp32 = propagate(f, pi, x, u, xi, disp("jvp", "closed"), false).delta_next;
  model->to(torch::kDouble);
  policy->to(torch::kDouble);
  const auto truth = propagate(f, pi, x.to(torch::kDouble), u.to(torch::kDouble), xi.to(torch::kDouble),
                               disp("jvp", "closed"), false)
                         .delta_next;
  const double fd_err = ((fd32.to(torch::kDouble) - truth).norm() / truth.norm()).item<double>();
  const double jvp_err = ((jvp32.to(torch::kDouble) - truth).norm() / truth.norm()).item<double>();
  RecordProperty("fd32_relative_error", std::to_string(fd_err));
  RecordProperty("jvp32_relative_error", std::to_string(jvp_err));
  std::printf("float32, sigma = 0.01: finite-difference relative error %.3g, JVP relative error %.3g\n", fd_err,
              jvp_err);
  EXPECT_LT(jvp_err, 1e-5);
  EXPECT_GT(fd_err, jvp_err);
}

TEST(ContractionLoss, GradientsOfEnergiesAndLossesMatchFiniteDifferences) {
  seed_torch(2);
  models::ContractionMetricConfig mc;
  mc.hidden = 6;
  models::ContractionMetric metric(3, mc);
  metric->to(torch::kDouble);
  const auto x = torch::randn({5, 3}, torch::kDouble);
  Displacements d;
  d.xi = torch::randn({5, 3}, torch::kDouble).requires_grad_(true);
  d.next_state = torch::randn({2, 5, 3}, torch::kDouble);
  d.delta_next = torch::randn({2, 5, 3}, torch::kDouble).requires_grad_(true);
  std::vector<torch::Tensor> inputs = metric->parameters();
  inputs.push_back(d.xi);
  inputs.push_back(d.delta_next);
  for (const std::string form : {"ratio", "raw"}) {
    for (const std::string reduce : {"mean", "max"}) {
      auto f = [&] {
        const auto e = energies(metric, x, d, reduce);
        return contraction_loss(e.now, e.next, 0.95, 3.0, form);
      };
      EXPECT_LT(test::max_gradient_error(f, inputs), 1e-6) << form << " " << reduce;
    }
  }
  ContractionLossConfig lc;
  auto total = [&] { return metric_loss(energies(metric, x, d, "mean"), lc, 2.0).total; };
  EXPECT_LT(test::max_gradient_error(total, inputs), 1e-6);
  // The condition penalty alone, on matrices with separated eigenvalues.
  const auto Q = std::get<0>(torch::linalg_qr(torch::randn({4, 3, 3}, torch::kDouble)));
  const auto lam = torch::tensor({1.0, 2.0, 4.0}, torch::kDouble).requires_grad_(true);
  auto cond = [&] { return condition_penalty(torch::matmul(Q * lam, Q.transpose(-1, -2))); };
  EXPECT_LT(test::max_gradient_error(cond, {lam}), 1e-6);
  EXPECT_NEAR(cond().item<double>(), 16.0, 1e-9);
}

TEST(ContractionLoss, SymmetryPenaltyAndBetaSchedule) {
  const auto M = torch::tensor({{1.0, 2.0}, {0.0, 1.0}}, torch::kDouble).unsqueeze(0);
  EXPECT_DOUBLE_EQ(symmetry_penalty(M).item<double>(), 8.0);
  ContractionLossConfig c;
  EXPECT_DOUBLE_EQ(annealed_beta(c, 0), c.beta_start);
  EXPECT_NEAR(annealed_beta(c, c.beta_anneal_updates / 2), std::sqrt(c.beta_start * c.beta_end), 1e-9);
  EXPECT_DOUBLE_EQ(annealed_beta(c, 10 * c.beta_anneal_updates), c.beta_end);
}

TEST(ContractionLoss, LinearSystemsWithIdentityMetric) {
  seed_torch(3);
  auto metric = identity_metric(2);
  const auto B = torch::zeros({2, 1});
  // ‖A‖₂ = 0.8 < α: contracting in the Euclidean metric.
  const auto A_contract = torch::tensor({{0.8, 0.0}, {0.0, -0.6}});
  const double contracting = hinge_of(metric, linear_system(A_contract, B), 2, 100.0);
  // ‖A‖₂ = 1.2 in every direction: expanding.
  const auto A_expand = torch::tensor({{1.2, 0.0}, {0.0, 1.2}});
  const double expanding = hinge_of(metric, linear_system(A_expand, B), 2, 100.0);
  EXPECT_LT(contracting, 1e-6);
  EXPECT_NEAR(expanding, 1.44 - 0.9025, 1e-3);
}

TEST(ContractionLoss, LearnedMetricFindsANonEuclideanContraction) {
  seed_torch(4);
  // Spectral radius 0.5 but ‖A‖₂ ≈ 1.21: contracting only in a non-Euclidean metric.
  const auto A = torch::tensor({{0.5, 1.0}, {0.0, 0.5}});
  const auto f = linear_system(A, torch::zeros({2, 1}));
  auto euclid = identity_metric(2);
  const double identity_loss = hinge_of(euclid, f, 2, 100.0);
  models::ContractionMetricConfig mc;
  models::ContractionMetric metric(2, mc);
  ContractionLossConfig lc;
  lc.beta_start = lc.beta_end = 100.0;
  MetricLearner learner(metric, models::OptimizerConfig{}, lc, disp("finite_difference", "open"));
  for (int i = 0; i < 1500; ++i) {
    const auto x = torch::rand({256, 2}) * 2 - 1;
    learner.update(f, nullptr, x, torch::zeros({256, 1}));
  }
  const double learned_loss = hinge_of(metric, f, 2, 100.0);
  RecordProperty("identity_loss", std::to_string(identity_loss));
  RecordProperty("learned_loss", std::to_string(learned_loss));
  std::printf("hinge with M = I: %.4g, with the learned metric: %.4g\n", identity_loss, learned_loss);
  EXPECT_GT(identity_loss, 0.05);
  EXPECT_LT(learned_loss, 1e-3);
}

TEST(Stability, ClosedLoopTermReachesThePolicyOpenLoopDoesNot) {
  seed_torch(5);
  models::GaussianPolicy policy(models::GaussianPolicyOptions{2, 1, {16, 16}, -20.0, 2.0, {}, {}});
  Controller pi = [&](const torch::Tensor& x) { return policy->mean_action(x); };
  const auto f = linear_system(torch::tensor({{1.0, 0.1}, {0.0, 1.0}}), torch::tensor({{0.0}, {0.5}}));
  models::ContractionMetric metric(2, models::ContractionMetricConfig{});
  const auto x = torch::randn({128, 2});
  const auto u = torch::zeros({128, 1});
  ContractionLossConfig lc;
  for (const std::string form : {"finite_difference", "jvp"}) {
    for (auto& p : policy->parameters()) p.mutable_grad() = torch::Tensor();
    const auto closed = policy_stability_term(metric, f, pi, x, u, disp(form, "closed"), lc, 10.0);
    closed.backward();
    double norm = 0.0;
    for (const auto& p : policy->parameters())
      if (p.grad().defined()) norm += p.grad().square().sum().item<double>();
    EXPECT_GT(norm, 0.0) << form;
    for (const auto& p : metric->parameters()) EXPECT_FALSE(p.grad().defined()) << form;

    for (auto& p : policy->parameters()) p.mutable_grad() = torch::Tensor();
    const auto open = policy_stability_term(metric, f, pi, x, u, disp(form, "open"), lc, 10.0);
    if (open.requires_grad()) open.backward();
    for (const auto& p : policy->parameters()) {
      EXPECT_TRUE(!p.grad().defined() || p.grad().abs().max().item<double>() == 0.0) << form;
    }
  }
}

TEST(Stability, AdaptiveWeightFollowsTheReturn) {
  StabilityConfig c;
  AdaptiveStabilityWeight w(c);
  EXPECT_DOUBLE_EQ(w.value(), 0.1);
  w.update(-500);  // first return: reference only
  EXPECT_DOUBLE_EQ(w.value(), 0.1);
  w.update(-400);  // improved
  EXPECT_DOUBLE_EQ(w.value(), 0.1 * 0.995);
  w.update(-450);  // worse
  EXPECT_DOUBLE_EQ(w.value(), 0.1 * 0.995 * 1.02);
  for (int i = 0; i < 2000; ++i) w.update(-1000 - i);
  EXPECT_DOUBLE_EQ(w.value(), 2.0);
  for (int i = 0; i < 2000; ++i) w.update(i);
  EXPECT_DOUBLE_EQ(w.value(), 0.05);
  StabilityConfig off;
  off.beta_stab_init = 0.0;
  AdaptiveStabilityWeight z(off);
  z.update(1);
  z.update(0);
  EXPECT_EQ(z.value(), 0.0);
}

TEST(Diagnostics, RateAndRatio) {
  Energies e;
  e.now = torch::tensor({1.0, 1.0, 2.0, 4.0});
  e.next = torch::tensor({0.5, 1.0, 1.0, 8.0});
  const auto d = diagnose(e, 0.95);
  EXPECT_DOUBLE_EQ(d.contraction_rate, 0.5);
  EXPECT_NEAR(d.energy_ratio, (0.5 + 1.0 + 0.5 + 2.0) / 4, 1e-7);
}

TEST(ContractionLoss, RawHingeSeparatesContractingFromExpandingPairsAtTheEnergiesScale) {
  // Energies of σ = 0.01 displacements are O(1e-4); the hinge must still tell the pairs apart.
  for (const double scale : {1e-6, 1e-4, 1.0}) {
    const auto e_now = torch::full({64}, scale, torch::kDouble) * (1 + torch::rand({64}, torch::kDouble));
    const double beta = 10.0, alpha = 0.95;
    const double contracting = contraction_loss(e_now, 0.5 * e_now, alpha, beta, "raw").item<double>();
    const double expanding = contraction_loss(e_now, 2.0 * e_now, alpha, beta, "raw").item<double>();
    // softplus(β·g)/β at the normalised gaps g = −0.4025·E/Ē and +1.0975·E/Ē.
    EXPECT_LT(contracting, std::log(2.0) / beta) << scale;
    EXPECT_GT(expanding, 1.0) << scale;
    EXPECT_GT(expanding, 10 * contracting) << scale;
  }
}

TEST(ContractionLoss, RawHingeIsTheSoftplusOfTheNormalisedGap) {
  const auto e_now = torch::tensor({1e-4, 3e-4}, torch::kDouble);
  const auto e_next = torch::tensor({0.5e-4, 4e-4}, torch::kDouble);
  const double beta = 2.0, a2 = 0.9 * 0.9, mean = 2e-4;
  double expected = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double g = (e_next[i].item<double>() - a2 * e_now[i].item<double>()) / mean;
    expected += std::log1p(std::exp(beta * g)) / beta / 2;
  }
  EXPECT_NEAR(contraction_loss(e_now, e_next, 0.9, beta, "raw").item<double>(), expected, 1e-12);
}

TEST(ContractionLoss, TheDifferenceFormIsEq16AsWrittenAndSitsAtLog2OverBetaForSmallEnergies) {
  const auto e_now = torch::tensor({1e-4, 3e-4}, torch::kDouble);
  const auto e_next = torch::tensor({0.5e-4, 4e-4}, torch::kDouble);
  const double beta = 2.0, a2 = 0.9 * 0.9;
  double expected = 0.0;
  for (int i = 0; i < 2; ++i) {
    const double g = e_next[i].item<double>() - a2 * e_now[i].item<double>();
    expected += std::log1p(std::exp(beta * g)) / beta / 2;
  }
  EXPECT_NEAR(contraction_loss(e_now, e_next, 0.9, beta, "difference").item<double>(), expected, 1e-15);
  // At σ = 0.01's energies contracting and expanding pairs are both within 1e-3 of log(2)/β.
  const double c = contraction_loss(e_now, 0.5 * e_now, 0.95, 10.0, "difference").item<double>();
  const double x = contraction_loss(e_now, 2.0 * e_now, 0.95, 10.0, "difference").item<double>();
  EXPECT_NEAR(c, std::log(2.0) / 10.0, 1e-3);
  EXPECT_NEAR(x, std::log(2.0) / 10.0, 1e-3);
  EXPECT_LT(c, x);
}

TEST(Energies, NextEnergyUsesTheMetricAtTheNextState) {
  torch::manual_seed(3);
  models::ContractionMetric metric(2, models::ContractionMetricConfig{});
  metric->to(torch::kDouble);
  const auto x = torch::randn({8, 2}, torch::kDouble);
  Displacements d;
  d.xi = torch::randn({8, 2}, torch::kDouble) * 0.01;
  d.next_state = (x + 3.0).unsqueeze(0);  // far from x: M differs there
  d.delta_next = torch::randn({1, 8, 2}, torch::kDouble) * 0.01;
  torch::NoGradGuard g;
  const auto e = energies(metric, x, d, "mean");
  const auto M_next = metric->forward(d.next_state[0]);
  const auto M_now = metric->forward(x);
  EXPECT_TRUE(torch::allclose(e.next, models::quadratic_form(M_next, d.delta_next[0]), 1e-12, 1e-15));
  EXPECT_FALSE(torch::allclose(e.next, models::quadratic_form(M_now, d.delta_next[0]), 1e-3, 0));
  EXPECT_TRUE(torch::allclose(e.now, models::quadratic_form(M_now, d.xi), 1e-12, 1e-15));
}

TEST(Energies, MemberReductionsAreTheMeanTheMaxAndTheCombinedModel) {
  const auto metric = identity_metric(2);
  auto m = metric;
  const auto x = torch::zeros({3, 2}, torch::kDouble);
  Displacements d;
  d.xi = torch::ones({3, 2}, torch::kDouble);
  d.next_state = torch::zeros({2, 3, 2}, torch::kDouble);
  // Member 0 moves the displacement to (1, 0), member 1 to (0, 3): energies 1 and 9.
  d.delta_next = torch::zeros({2, 3, 2}, torch::kDouble);
  d.delta_next.select(0, 0).select(1, 0).fill_(1.0);
  d.delta_next.select(0, 1).select(1, 1).fill_(3.0);
  EXPECT_TRUE(torch::allclose(energies(m, x, d, "mean").next, torch::full({3}, 5.0, torch::kDouble)));
  EXPECT_TRUE(torch::allclose(energies(m, x, d, "max").next, torch::full({3}, 9.0, torch::kDouble)));
  EXPECT_THROW(energies(m, x, d, "weighted"), cdm::Error);
  // The combined model Σ w_k f_k with w = (0.75, 0.25): δx' = (0.75, 0.75), energy 1.125.
  const auto w = torch::tensor({0.75, 0.25}, torch::kDouble);
  const Dynamics members = [&d](const torch::Tensor&, const torch::Tensor&) { return d.delta_next; };
  const auto combined = combined_dynamics(members, [w] { return w; });
  Displacements dc = d;
  dc.delta_next = combined(x, torch::zeros({3, 1}, torch::kDouble));
  dc.next_state = torch::zeros({1, 3, 2}, torch::kDouble);
  ASSERT_EQ(dc.delta_next.size(0), 1);
  EXPECT_TRUE(torch::allclose(energies(m, x, dc, "weighted").next, torch::full({3}, 1.125, torch::kDouble)));
}

TEST(Displacement, CombinedTangentIsTheWeightedSumOfTheMembers) {
  ClosedLoopModel c;
  const auto weights = [&c] { return torch::tensor({0.1, 0.2, 0.3, 0.25, 0.15}, torch::kDouble); };
  const auto f = combined_dynamics(c.f, weights);
  const auto tf = combined_tangent(c.tangents.f, weights);
  const auto x = torch::randn({6, 4}, torch::kDouble);
  const auto xi = torch::randn({6, 4}, torch::kDouble) * 0.01;
  const auto cfg = disp("jvp", "closed");
  const auto exact = propagate(f, c.pi, x, {}, xi, cfg, false);
  const auto fwd = propagate(f, c.pi, x, {}, xi, cfg, false, Tangents{tf, c.tangents.controller});
  EXPECT_EQ(exact.delta_next.size(0), 1);
  EXPECT_TRUE(torch::allclose(exact.delta_next, fwd.delta_next, 1e-9, 1e-12));
  const auto per_member = propagate(c.f, c.pi, x, {}, xi, cfg, false);
  const auto w = weights().view({-1, 1, 1});
  EXPECT_TRUE(torch::allclose(exact.delta_next[0], (per_member.delta_next * w).sum(0), 1e-9, 1e-12));
}
