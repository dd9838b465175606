// Learned CCM: C3M's discrete-time condition on known linear systems, the exact closed-loop
// Jacobian against finite differences, the dual metric's spectrum, the agent through the registry
// and its checkpoints.

#include <cmath>
#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "baselines/learned_ccm/condition.h"
#include "baselines/learned_ccm/dual_metric.h"
#include "baselines/learned_ccm/learned_ccm.h"
#include "cdm/core/random.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/gaussian_policy.h"
#include "cdm/nn/adam.h"
#include "experiments/algorithms.h"
#include "tests/support/error_of.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using namespace cdm::baselines;
using ::testing::HasSubstr;
using test::error_of;

namespace {

// x' = A x + B u closed by u = K x, in forward mode (one member).
struct LinearFeedbackLoop {
  torch::Tensor A, B, K;
  contraction::DynamicsTangent f() const {
    return [A = A, B = B](const torch::Tensor& x, const torch::Tensor& u, const torch::Tensor& dx,
                          const torch::Tensor& du) {
      auto y = torch::matmul(x, A.t()) + torch::matmul(u, B.t());
      auto dy = torch::matmul(dx, A.t()) + torch::matmul(du, B.t());
      return std::pair{y.unsqueeze(0), dy.unsqueeze(0)};
    };
  }
  contraction::ControllerTangent pi() const {
    return [K = K](const torch::Tensor& x, const torch::Tensor& dx) {
      return std::pair{torch::matmul(x, K.t()), torch::matmul(dx, K.t())};
    };
  }
  torch::Tensor closed() const { return A + torch::matmul(B, K); }
};

// W(x) = w_lb·I + (a·I)ᵀ(a·I) exactly: the network's output is the constant a·I.
DualMetric constant_metric(int64_t n, double w_lb, double a) {
  DualMetricConfig c;
  c.hidden = 8;
  c.w_lb = w_lb;
  DualMetric m(n, c);
  torch::NoGradGuard g;
  for (auto& p : m->parameters()) p.zero_();
  m->parameters().back().copy_((a * torch::eye(n)).flatten());
  return m;
}

CcmConfig ccm(double alpha, double margin) {
  CcmConfig c;
  c.alpha = alpha;
  c.margin = margin;
  c.directions = 16;
  return c;
}

// A learned-CCM agent made through the registry.
struct Agent {
  std::unique_ptr<agents::Algorithm> algorithm;
  LearnedCcm& agent;
  explicit Agent(const agents::RunConfig& c)
      : algorithm(experiments::make_algorithm("learned_ccm", c, torch::kCPU)),
        agent(dynamic_cast<LearnedCcm&>(*algorithm)) {}
};

agents::RunConfig tiny() { return test::tiny_config("pendulum", "learned_ccm"); }

std::vector<torch::Tensor> all_state(LearnedCcm& a) {
  std::vector<torch::Tensor> out;
  for (auto& p : a.learner().policy()->parameters()) out.push_back(p.detach().clone());
  for (auto& p : a.learner().critic()->parameters()) out.push_back(p.detach().clone());
  for (auto& p : a.learner().target_critic()->parameters()) out.push_back(p.detach().clone());
  for (auto& p : a.model()->parameters()) out.push_back(p.detach().clone());
  for (auto& b : a.model()->buffers()) out.push_back(b.detach().clone());
  for (auto& p : a.metric()->parameters()) out.push_back(p.detach().clone());
  for (auto& b : a.metric()->buffers()) out.push_back(b.detach().clone());
  return out;
}

}  // namespace

TEST(LearnedCcmCondition, LinearSystemGivesTheHandComputedMatrix) {
  seed_torch(0);
  const LinearFeedbackLoop sys{torch::tensor({{1.0, 0.1}, {-0.2, 0.9}}), torch::tensor({{0.0}, {0.1}}),
                       torch::tensor({{-1.0, -0.5}})};
  const auto x = torch::randn({32, 2}) * 2;
  const auto lin = closed_loop_jacobian(sys.f(), sys.pi(), x);
  ASSERT_EQ(lin.jacobian.sizes(), (std::vector<int64_t>{1, 32, 2, 2}));
  const auto Acl = sys.closed();
  EXPECT_TRUE(torch::allclose(lin.jacobian[0], Acl.expand({32, 2, 2}), 0, 1e-6));
  const auto x_next = torch::matmul(x, Acl.t());
  EXPECT_TRUE(torch::allclose(lin.next_state[0], x_next, 0, 1e-6));

  // A state-dependent W: C = A_cl W(x) A_clᵀ − α² W(x'), with W(x') at the successor.
  DualMetricConfig mc;
  mc.hidden = 16;
  DualMetric metric(2, mc);
  const double alpha = 0.9;
  const auto t = ccm_terms(metric, lin, x, ccm(alpha, 0.01));
  torch::NoGradGuard g;
  const auto W = metric->forward(x), W_next = metric->forward(x_next);
  const auto by_hand = torch::matmul(torch::matmul(Acl, W), Acl.t()) - alpha * alpha * W_next;
  EXPECT_TRUE(torch::allclose(t.condition[0], by_hand, 1e-5, 1e-5));
  // The same with W(x) in place of W(x') is measurably different, so the check above can fail.
  const auto wrong = torch::matmul(torch::matmul(Acl, W), Acl.t()) - alpha * alpha * W;
  EXPECT_GT((wrong - by_hand).abs().max().item<double>(), 1e-3);
  // And so is the primal form A_clᵀ W A_cl (the transpose on the wrong side).
  const auto transposed = torch::matmul(torch::matmul(Acl.t(), W), Acl) - alpha * alpha * W_next;
  EXPECT_GT((transposed - by_hand).abs().max().item<double>(), 1e-3);
}

TEST(LearnedCcmCondition, HingeIsZeroForAContractingLoopAndPositiveForAnExpandingOne) {
  seed_torch(1);
  const double alpha = 0.95, margin = 0.01;
  auto metric = constant_metric(3, 1.0, 0.0);  // W = I
  const auto x = torch::randn({64, 3});
  const auto zero = torch::zeros({1, 3});
  for (const double rate : {0.5, 1.2}) {
    const LinearFeedbackLoop sys{rate * torch::eye(3), torch::zeros({3, 1}), zero};
    const auto t = ccm_terms(metric, closed_loop_jacobian(sys.f(), sys.pi(), x), x, ccm(alpha, margin));
    // C = (rate² − α²)·I, so zᵀ(C + εI)z = rate² − α² + ε for every unit z.
    const double expected = std::max(0.0, rate * rate - alpha * alpha + margin);
    EXPECT_NEAR(t.condition_loss.item<double>(), expected, 1e-5) << rate;
    EXPECT_EQ(t.violation_fraction.item<double>(), rate < alpha ? 0.0 : 1.0) << rate;
    EXPECT_EQ(t.bound_loss.item<double>(), 0.0);  // W = I ⪯ w_ub·I
  }
  // A contraction slower than the margin asks for: ρ² − α² + ε > 0 although ρ < α.
  const LinearFeedbackLoop slow{0.945 * torch::eye(3), torch::zeros({3, 1}), zero};
  const auto t = ccm_terms(metric, closed_loop_jacobian(slow.f(), slow.pi(), x), x, ccm(alpha, margin));
  EXPECT_GT(t.condition_loss.item<double>(), 0.0);
  EXPECT_EQ(t.violation_fraction.item<double>(), 0.0);
}

TEST(LearnedCcmCondition, BoundHingeMeasuresTheExcessOverWub) {
  seed_torch(2);
  auto metric = constant_metric(2, 1.0, 4.0);  // W = 17·I
  const auto x = torch::randn({16, 2});
  const LinearFeedbackLoop sys{0.5 * torch::eye(2), torch::zeros({2, 1}), torch::zeros({1, 2})};
  const auto t = ccm_terms(metric, closed_loop_jacobian(sys.f(), sys.pi(), x), x, ccm(0.95, 0.0));
  EXPECT_NEAR(t.bound_loss.item<double>(), 17.0 - metric->config().w_ub, 1e-4);
}

TEST(LearnedCcmCondition, MetricLearnsToCertifyAStableLoopThatIsNotContractingInTheIdentity) {
  // A_cl = [[0.8, 1], [0, 0.8]]: spectral radius 0.8 < α = 0.95 but ‖A_cl‖ ≈ 1.44, so W = I fails;
  // W = 5·diag(1, 0.04) certifies it within the bounds (‖T⁻¹A_cl T‖ ≈ 0.91 for T = diag(1, 0.2)).
  seed_torch(3);
  const LinearFeedbackLoop sys{torch::tensor({{0.8, 1.0}, {0.0, 0.8}}), torch::zeros({2, 1}), torch::zeros({1, 2})};
  DualMetricConfig mc;
  mc.hidden = 32;
  DualMetric metric(2, mc);
  nn::Adam opt(metric->parameters(), nn::AdamOptions{});
  const auto c = ccm(0.95, 0.0);
  auto x_eval = torch::randn({256, 2});
  const auto lin_eval = closed_loop_jacobian(sys.f(), sys.pi(), x_eval);
  const double before = ccm_terms(metric, lin_eval, x_eval, c).violation_fraction.item<double>();
  auto identity = constant_metric(2, 1.0, 0.0);
  EXPECT_EQ(ccm_terms(identity, lin_eval, x_eval, c).violation_fraction.item<double>(), 1.0);
  for (int i = 0; i < 1500; ++i) {
    const auto x = torch::randn({128, 2});
    const auto t = ccm_terms(metric, closed_loop_jacobian(sys.f(), sys.pi(), x), x, c);
    opt.zero_grad();
    (t.condition_loss + t.bound_loss).backward();
    opt.step();
  }
  const auto after = ccm_terms(metric, lin_eval, x_eval, c);
  EXPECT_LT(after.violation_fraction.item<double>(), 0.05) << "before " << before;
  EXPECT_LT(after.condition_loss.item<double>(), 1e-3);
}

TEST(LearnedCcmCondition, JacobianOfTheLearnedClosedLoopEqualsFiniteDifferencesInDouble) {
  seed_torch(4);
  models::DynamicsEnsembleConfig mc;
  mc.members = 3;
  mc.hidden = 32;
  mc.layers = 2;
  models::DynamicsEnsemble model(3, 1, mc);
  models::GaussianPolicy policy(models::GaussianPolicyOptions{3, 1, {32, 32}, -20.0, 2.0, {-2.0}, {2.0}});
  model->to(torch::kDouble);
  policy->to(torch::kDouble);
  model->fit_normalizers(torch::randn({200, 3}, torch::kDouble), torch::randn({200, 1}, torch::kDouble),
                         torch::randn({200, 3}, torch::kDouble) * 0.3);
  model->eval();
  const auto weights = [&] { return model->weights(); };
  const auto f = contraction::combined_tangent(
      [&](const torch::Tensor& x, const torch::Tensor& u, const torch::Tensor& dx, const torch::Tensor& du) {
        return model->predict_members_tangent(x, u, dx, du);
      },
      weights);
  const auto pi = [&](const torch::Tensor& x, const torch::Tensor& dx) { return policy->mean_action_tangent(x, dx); };
  const auto step = contraction::combined_dynamics(
      [&](const torch::Tensor& x, const torch::Tensor& u) { return model->predict_members(x, u); }, weights);
  torch::NoGradGuard g;
  const auto x = torch::randn({16, 3}, torch::kDouble);
  const auto lin = closed_loop_jacobian(f, pi, x);
  const double h = 1e-6;
  auto fd = torch::zeros({16, 3, 3}, torch::kDouble);
  for (int64_t i = 0; i < 3; ++i) {
    auto e = torch::zeros({1, 3}, torch::kDouble);
    e[0][i] = h;
    const auto plus = step(x + e, policy->mean_action(x + e))[0];
    const auto minus = step(x - e, policy->mean_action(x - e))[0];
    fd.select(2, i).copy_((plus - minus) / (2 * h));
  }
  // Central differences: O(h²) truncation, O(1e-16/h) rounding.
  EXPECT_LT((lin.jacobian[0] - fd).abs().max().item<double>(), 1e-7);
  EXPECT_GT(fd.abs().max().item<double>(), 1e-2);  // a non-trivial Jacobian
  EXPECT_TRUE(torch::allclose(lin.next_state[0], step(x, policy->mean_action(x))[0], 0, 1e-12));
  // The policy's part matters: the open-loop Jacobian ∂f/∂x alone differs.
  const auto open = closed_loop_jacobian(f, [&](const torch::Tensor& s, const torch::Tensor& ds) {
    return std::pair{policy->mean_action(s), torch::zeros({ds.size(0), 1}, torch::kDouble)};
  }, x);
  EXPECT_GT((open.jacobian[0] - fd).abs().max().item<double>(), 1e-4);
}

TEST(DualMetric, SpectrumIsAtLeastTheLowerBound) {
  seed_torch(5);
  DualMetricConfig c;
  c.w_lb = 0.1;
  DualMetric metric(4, c);
  // Larger weights and far-away states too.
  {
    torch::NoGradGuard g;
    for (auto& p : metric->parameters()) p.mul_(3.0);
  }
  const auto x = torch::randn({512, 4}) * 10;
  const auto W = metric->forward(x);
  EXPECT_TRUE(torch::equal(W, W.transpose(-1, -2)));
  const auto eig = torch::linalg_eigvalsh(W.to(torch::kDouble));
  EXPECT_GE(eig.min().item<double>(), c.w_lb * (1 - 1e-5));
  const auto s = metric->spectrum(x);
  EXPECT_GE(s.lambda_min.min().item<double>(), c.w_lb * (1 - 1e-5));
  EXPECT_TRUE(torch::all(s.lambda_max >= s.lambda_min).item<bool>());
  // With A = 0 the lower bound is attained.
  auto zero = constant_metric(4, 0.1, 0.0);
  EXPECT_NEAR(zero->spectrum(x).lambda_min.max().item<double>(), 0.1, 1e-6);
}

TEST(DualMetric, BoundsAreValidated) {
  DualMetricConfig c;
  c.w_lb = 10;
  c.w_ub = 5;
  EXPECT_THAT(error_of([&] { c.validate(); }), HasSubstr("metric.w_ub"));
  auto config = tiny();
  EXPECT_THAT(error_of([&] { config::apply_override(config, "ccm.alpha=1.5"); }), HasSubstr("ccm.alpha"));
}

TEST(LearnedCcm, IteratesThroughTheRegistryWithFiniteLosses) {
  auto config = tiny();
  config.settings<LearnedCcmSettings>().ccm.alpha = 0.5;  // a demanding rate: the condition is violated
  Agent a(config);
  auto& agent = a.agent;
  EXPECT_EQ(agent.name(), "learned_ccm");
  auto s = agent.iterate();
  EXPECT_TRUE(std::isnan(s.value("dynamics_loss")));  // still warming up
  agent.iterate();
  s = agent.iterate();
  EXPECT_EQ(agent.env_steps(), 300);
  EXPECT_EQ(agent.model_trainings(), 1);
  EXPECT_EQ(agent.metric_updates(), 5);
  EXPECT_EQ(agent.metric_optimizer().steps(), 5);
  for (const char* k : {"dynamics_loss", "metric_loss", "condition_loss", "bound_loss"}) {
    EXPECT_TRUE(std::isfinite(s.value(k))) << k;
    EXPECT_GE(s.value(k), 0.0) << k;
  }
  EXPECT_NEAR(s.value("metric_loss"), s.value("condition_loss") + s.value("bound_loss"), 1e-6);
  EXPECT_GT(s.value("violation_fraction"), 0.0);
  EXPECT_LE(s.value("violation_fraction"), 1.0);
  EXPECT_GE(s.value("metric_lambda_min"), agent.settings().metric.w_lb * (1 - 1e-5));
  EXPECT_GE(s.value("metric_lambda_max"), s.value("metric_lambda_min"));
  s = agent.iterate();
  EXPECT_TRUE(std::isfinite(s.value("q_loss")));
  EXPECT_TRUE(std::isfinite(s.value("ccm_loss")));
  EXPECT_GT(s.value("ccm_loss"), 0.0);
  ASSERT_EQ(s.values.size(), agent.stat_columns().size());
  for (size_t i = 0; i < s.values.size(); ++i) EXPECT_EQ(s.values[i].first, agent.stat_columns()[i]);

  // The policy's term sends gradient to the policy only.
  auto& policy = agent.learner().policy();
  const auto obs = agent.replay().sample(32, agent.runner().rng(), torch::kCPU).obs;
  auto clear = [](torch::nn::Module& m) {
    for (auto& p : m.parameters()) p.mutable_grad() = torch::Tensor();
  };
  clear(*policy);
  clear(*agent.model());
  clear(*agent.metric());
  const auto term = agent.policy_term(policy, obs);
  ASSERT_GT(term.item<double>(), 0.0);
  term.backward();
  double norm = 0.0;
  for (const auto& p : policy->parameters()) {
    if (p.grad().defined()) norm += p.grad().square().sum().item<double>();
  }
  EXPECT_GT(norm, 0.0);
  for (const auto& p : agent.model()->parameters()) EXPECT_FALSE(p.grad().defined());
  for (const auto& p : agent.metric()->parameters()) EXPECT_FALSE(p.grad().defined());
  // The freezing is undone afterwards: W still learns.
  EXPECT_TRUE(agent.metric()->parameters()[0].requires_grad());
  // The term is β times the condition hinge of the closed loop at the given states.
  seed_torch(7);
  const double weighted = agent.policy_term(policy, obs).item<double>();
  seed_torch(7);
  torch::NoGradGuard g;
  const auto t = ccm_terms(agent.metric(), agent.linearize(policy, obs), obs, agent.settings().ccm);
  EXPECT_NEAR(weighted, agent.settings().ccm.beta * t.condition_loss.item<double>(), 1e-6);
}

TEST(LearnedCcm, ZeroBetaLeavesThePolicyTermOut) {
  auto config = tiny();
  config.settings<LearnedCcmSettings>().ccm.beta = 0.0;
  Agent a(config);
  agents::IterationStats s;
  for (int i = 0; i < 4; ++i) s = a.agent.iterate();
  EXPECT_TRUE(std::isnan(s.value("ccm_loss")));
  EXPECT_TRUE(std::isfinite(s.value("metric_loss")));  // W still learns
}

TEST(LearnedCcm, CheckpointRoundTripRestoresEverything) {
  cdm::test::TempDir dir;
  const std::string path = (dir.path() / "a.pt").string();
  Agent ca(tiny());
  auto& a = ca.agent;
  for (int i = 0; i < 4; ++i) a.iterate();
  agents::save_checkpoint(a, path);
  Agent cb(tiny());
  auto& b = cb.agent;
  agents::load_checkpoint(b, path);
  EXPECT_EQ(b.env_steps(), a.env_steps());
  EXPECT_EQ(b.iteration(), a.iteration());
  EXPECT_EQ(b.fingerprint(), a.fingerprint());
  EXPECT_EQ(b.replay().size(), a.replay().size());
  EXPECT_EQ(b.model_trainings(), a.model_trainings());
  EXPECT_EQ(b.metric_updates(), a.metric_updates());
  EXPECT_EQ(b.metric_optimizer().steps(), a.metric_optimizer().steps());
  const auto pa = all_state(a), pb = all_state(b);
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i])) << i;
  // The restored policy acts and the restored W measures as the saved ones.
  EXPECT_EQ(b.evaluate(1, 9).mean, a.evaluate(1, 9).mean);
  const auto x = torch::randn({8, 3});
  EXPECT_TRUE(torch::equal(b.metric()->forward(x), a.metric()->forward(x)));
  // Training goes on from the restored counters.
  const auto sb = b.iterate();
  EXPECT_EQ(sb.env_steps, 500);
  EXPECT_EQ(sb.iteration, 5);
  EXPECT_EQ(b.metric_updates(), a.metric_updates() + 5);
  EXPECT_EQ(b.metric_optimizer().steps(), a.metric_optimizer().steps() + 5);
  // A checkpoint of a metric of another size is refused.
  auto wide = tiny();
  wide.settings<LearnedCcmSettings>().metric.hidden = 64;
  Agent other(wide);
  EXPECT_THAT(error_of([&] { agents::load_checkpoint(other.agent, path); }), HasSubstr("does not match"));
}
