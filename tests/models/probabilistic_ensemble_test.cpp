// The probabilistic ensemble: its loss against hand-computed values, the bounded log-variance, the
// grouped forward of the propagation modes against each member's own prediction.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/models/probabilistic_ensemble.h"

using namespace cdm;
using models::ProbabilisticEnsemble;
using models::ProbabilisticEnsembleConfig;
using models::Propagator;

namespace {

ProbabilisticEnsembleConfig small_ensemble_config(int members = 5, int elites = 3) {
  ProbabilisticEnsembleConfig c;
  c.members = members;
  c.elites = elites;
  c.hidden = 16;
  c.layers = 2;
  return c;
}

// Bounds so narrow that every sample is its member's mean to ~1e-6.
void make_nearly_deterministic(ProbabilisticEnsemble& m) {
  torch::NoGradGuard no_grad;
  m->max_logvar.fill_(-30.0);
  m->min_logvar.fill_(-40.0);
}

}  // namespace

TEST(GaussianNll, MatchesAHandComputedValue) {
  // Member 0: μ = (1, 0), log σ² = (0, ln 4), y = (0, 2): entries 1 and 4/4 + ln 4.
  // Member 1: μ = (0.5, 0.5), log σ² = (−ln 2, 0), y = (0, 0): entries 0.25·2 − ln 2 and 0.25.
  const auto mean = torch::tensor({1.0, 0.0, 0.5, 0.5}).view({2, 1, 2});
  const auto logvar = torch::tensor({0.0, std::log(4.0), -std::log(2.0), 0.0}).view({2, 1, 2});
  const auto target = torch::tensor({0.0, 2.0, 0.0, 0.0}).view({2, 1, 2});
  const double m0 = (1.0 + 1.0 + std::log(4.0)) / 2, m1 = (0.5 - std::log(2.0) + 0.25) / 2;
  EXPECT_NEAR(models::gaussian_nll(mean, logvar, target).item<double>(), m0 + m1, 1e-6);
}

TEST(ProbabilisticEnsemble, LossIsTheSummedNllPlusTheBoundPenalty) {
  torch::manual_seed(0);
  ProbabilisticEnsemble m(3, 1, /*learn_reward=*/true, small_ensemble_config(4, 2));
  const auto obs = torch::randn({4, 8, 3}), act = torch::randn({4, 8, 1}), next = torch::randn({4, 8, 3});
  const auto reward = torch::randn({4, 8});
  const auto pred = m->forward_normalized(m->normalize_input(obs, act));
  const auto target = torch::cat({next - obs, reward.unsqueeze(-1)}, -1);
  // Initial bounds: 0.01 · (4 · 0.5 − 4 · (−10)).
  const double expected = models::gaussian_nll(pred.mean, pred.logvar, target).item<double>() + 0.01 * 4 * 10.5;
  EXPECT_NEAR(m->loss(obs, act, next, reward).item<double>(), expected, 1e-4);
  EXPECT_EQ(m->target_dim(), 4);
}

TEST(ProbabilisticEnsemble, TheLogVarianceStaysWithinItsBounds) {
  torch::manual_seed(1);
  ProbabilisticEnsemble m(2, 1, false, small_ensemble_config());
  {
    torch::NoGradGuard no_grad;
    for (auto& p : m->parameters()) p.mul_(50.0);  // extreme outputs
  }
  const auto pred = m->predict(torch::randn({64, 2}) * 10, torch::randn({64, 1}));
  const auto hi = m->max_logvar.detach(), lo = m->min_logvar.detach();
  EXPECT_TRUE(pred.logvar.le(hi + 1e-5).all().item<bool>());
  EXPECT_TRUE(pred.logvar.ge(lo - 1e-5).all().item<bool>());
}

TEST(ProbabilisticEnsemble, AConstantInputIsCentredButNotScaled) {
  // Column 1 of the observations never varies (Reacher's fingertip-to-target height): a model's
  // error of 1e-3 in it stays 1e-3 in the network's input instead of growing to 1e3.
  ProbabilisticEnsemble m(2, 1, /*learn_reward=*/false, small_ensemble_config());
  const auto x = torch::linspace(-1.0, 1.0, 50);
  const auto obs = torch::stack({x, torch::full({50}, 0.25)}, 1), act = (2 * x).unsqueeze(1);
  m->fit_input_normalizer(obs, act);
  const auto in = m->normalize_input(torch::tensor({{0.5, 0.251}}), torch::tensor({{1.0}}));
  const double sd = x.std(/*unbiased=*/false).item<double>();  // the population spread
  EXPECT_NEAR(in[0][0].item<double>(), 0.5 / sd, 1e-5);
  EXPECT_NEAR(in[0][1].item<double>(), 0.001, 1e-6);
  EXPECT_NEAR(in[0][2].item<double>(), 1.0 / (2 * sd), 1e-5);
  // The measured spread stays the model-noise scale: none in the constant input.
  EXPECT_LT(m->in_std[1].item<double>(), 1e-5);
}

TEST(ProbabilisticEnsemble, ElitesMustBeMembers) {
  EXPECT_THROW(ProbabilisticEnsemble(2, 1, false, small_ensemble_config(3, 4)), Error);
  ProbabilisticEnsemble m(2, 1, false, small_ensemble_config(5, 3));
  EXPECT_THROW(m->set_elites(torch::tensor({0, 1, 7})), Error);
  EXPECT_THROW(m->set_elites(torch::tensor({0, 1})), Error);
  m->set_elites(torch::tensor({4, 2, 0}));
  EXPECT_EQ(m->elites()[0].item<int64_t>(), 4);
}

TEST(Propagator, TsInfKeepsEachParticlesMemberAcrossSteps) {
  torch::manual_seed(2);
  ProbabilisticEnsemble m(2, 1, false, small_ensemble_config(5, 3));
  m->set_elites(torch::tensor({4, 1, 3}));
  make_nearly_deterministic(m);
  m->eval();
  const int64_t B = 31;
  Propagator p(m, Propagator::Mode::ts_inf, B);
  auto obs = torch::randn({B, 2});
  torch::Tensor first;
  for (int t = 0; t < 4; ++t) {
    const auto act = torch::randn({B, 1});
    const auto next = p.step(obs, act).next_obs;
    const auto members = p.last_members();
    if (t == 0) first = members.clone();
    EXPECT_TRUE(torch::equal(members, first)) << "step " << t;
    // Each row is its member's prediction.
    const auto all = m->predict(obs, act).mean;  // [K, B, n]
    const auto own = all.index({members, torch::arange(B)}) + obs;
    EXPECT_TRUE(torch::allclose(next, own, 1e-4, 1e-4)) << "step " << t;
    obs = next;
  }
  // Only elites, and every elite an equal share (31 rows: 11, 10, 10).
  const auto counts = torch::bincount(first, {}, 5);
  EXPECT_EQ(counts[0].item<int64_t>() + counts[2].item<int64_t>(), 0);
  for (int64_t e : {4, 1, 3}) EXPECT_GE(counts[e].item<int64_t>(), 10);
}

TEST(Propagator, Ts1DrawsAnEliteForEveryRowAndStep) {
  torch::manual_seed(3);
  ProbabilisticEnsemble m(2, 1, true, small_ensemble_config(5, 5));
  make_nearly_deterministic(m);
  m->eval();
  const int64_t B = 100;
  Propagator p(m, Propagator::Mode::ts1, B);
  const auto obs = torch::randn({B, 2}), act = torch::randn({B, 1});
  const auto a = p.step(obs, act);
  const auto first = p.last_members().clone();
  const auto b = p.step(obs, act);
  EXPECT_FALSE(torch::equal(first, p.last_members()));
  const auto pred = m->predict(obs, act).mean;
  const auto own = pred.index({p.last_members(), torch::arange(B)});
  EXPECT_TRUE(torch::allclose(b.next_obs, obs + own.narrow(1, 0, 2), 1e-4, 1e-4));
  EXPECT_TRUE(torch::allclose(b.reward, own.select(1, 2), 1e-4, 1e-4));
  EXPECT_EQ(b.reward.sizes(), (std::vector<int64_t>{B}));
}

TEST(Propagator, TheExpectationIsTheElitesMeanWithoutNoise) {
  torch::manual_seed(4);
  ProbabilisticEnsemble m(2, 1, false, small_ensemble_config(5, 2));
  m->set_elites(torch::tensor({3, 0}));
  m->eval();
  Propagator p(m, Propagator::Mode::expectation, 7);
  const auto obs = torch::randn({7, 2}), act = torch::randn({7, 1});
  const auto pred = m->predict(obs, act).mean;
  const auto expected = obs + (pred[3] + pred[0]) / 2;
  EXPECT_TRUE(torch::allclose(p.step(obs, act).next_obs, expected, 1e-5, 1e-5));
  EXPECT_TRUE(torch::equal(p.step(obs, act).next_obs, p.step(obs, act).next_obs));
  EXPECT_FALSE(p.step(obs, act).reward.defined());
}

TEST(Propagator, RefusesUnknownModesAndOtherBatchSizes) {
  EXPECT_THROW(Propagator::mode_of("ts2"), ConfigError);
  ProbabilisticEnsemble m(2, 1, false, small_ensemble_config());
  Propagator p(m, Propagator::mode_of("ts1"), 4);
  EXPECT_THROW(p.step(torch::zeros({5, 2}), torch::zeros({5, 1})), Error);
}
