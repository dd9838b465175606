#include "cdm/agents/sac.h"
#include "cdm/agents/sac_direct_gradients.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>
#include <torch/cuda.h>
#include <torch/torch.h>

#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/data/replay_buffer.h"
#include "cdm/nn/gemm.h"

namespace cdm::agents {
namespace {

using models::GaussianPolicyImpl;

const torch::Device kCpu(torch::kCPU);

SacConfig small_config(int width = 32) {
  SacConfig c;
  c.hidden_width = width;
  return c;
}

// A [B]-batch of standard-normal observations, actions in [−1, 1], rewards and ~20 % terminations,
// drawn from LibTorch's generator seeded with `seed`.
data::Batch random_batch(int64_t b, int64_t n, int64_t m, uint64_t seed) {
  torch::manual_seed(seed);
  data::Batch batch;
  batch.obs = torch::randn({b, n});
  batch.act = torch::rand({b, m}) * 2 - 1;
  batch.reward = torch::randn({b});
  batch.next_obs = torch::randn({b, n});
  batch.terminated = (torch::rand({b}) < 0.2).to(torch::kFloat);
  return batch;
}

std::vector<torch::Tensor> clone_all(const std::vector<torch::Tensor>& ts) {
  std::vector<torch::Tensor> out;
  for (const auto& t : ts) out.push_back(t.detach().clone());
  return out;
}

bool all_equal(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!torch::equal(a[i], b[i])) return false;
  return true;
}

// Every parameter of the learner, and log α, in one list.
std::vector<torch::Tensor> state_of(SacLearner& l) {
  auto out = l.policy()->parameters();
  for (const auto& p : l.critic()->parameters()) out.push_back(p);
  for (const auto& p : l.target_critic()->parameters()) out.push_back(p);
  out.push_back(l.log_alpha());
  return clone_all(out);
}

constexpr double kHalfLog2Pi = 0.91893853320467274178;

// log-density of a = c + s·tanh(u), u = μ + σε, by the change-of-variables formula written out.
double closed_form_log_prob(const std::vector<double>& eps, const std::vector<double>& log_std,
                            const std::vector<double>& mean, const std::vector<double>& scale) {
  double lp = 0;
  for (size_t j = 0; j < eps.size(); ++j) {
    const double u = mean[j] + std::exp(log_std[j]) * eps[j];
    const double t = std::tanh(u);
    lp += -0.5 * eps[j] * eps[j] - log_std[j] - kHalfLog2Pi - std::log(scale[j]) - std::log(1 - t * t);
  }
  return lp;
}

TEST(SacLogProb, MatchesTheClosedFormInDoublePrecision) {
  const std::vector<double> mean{0.3, -1.2, 2.5}, log_std{-0.5, 0.4, 0.0}, eps{0.7, -1.9, 1.3}, scale{2.0, 0.25, 1.0};
  const auto opt = torch::TensorOptions().dtype(torch::kDouble);
  const auto m = torch::tensor(mean, opt).view({1, 3}), ls = torch::tensor(log_std, opt).view({1, 3});
  const auto e = torch::tensor(eps, opt).view({1, 3}), s = torch::tensor(scale, opt);
  const auto u = m + ls.exp() * e;  // u₃ = 3.8: 1 − tanh² ≈ 2e-3, still exact in double
  const double ref = closed_form_log_prob(eps, log_std, mean, scale);
  EXPECT_NEAR(GaussianPolicyImpl::squashed_log_prob(e, ls, u, s).item<double>(), ref, 1e-12);
  // float32: the stable form keeps the error at float rounding of O(10) terms.
  const auto lp32 = GaussianPolicyImpl::squashed_log_prob(e.to(torch::kFloat), ls.to(torch::kFloat),
                                                         u.to(torch::kFloat), s.to(torch::kFloat));
  EXPECT_NEAR(lp32.item<double>(), ref, 1e-5);
}

TEST(SacLogProb, SampledActionsAndLogProbsMatchTheFormula) {
  seed_torch(0);
  SacLearner learner(4, 2, {-2.0, 0.5}, {1.0, 3.0}, small_config(), kCpu);
  auto& policy = learner.policy();
  const auto obs = torch::randn({8, 4});
  seed_torch(5);
  const auto sample = policy->sample(obs);
  seed_torch(5);
  const auto eps = torch::randn({8, 2}).to(torch::kDouble);  // the ε that sample() drew
  auto [mean, log_std] = policy->distribution(obs);
  mean = mean.detach().to(torch::kDouble);
  log_std = log_std.detach().to(torch::kDouble);
  const std::vector<double> c{-0.5, 1.75}, s{1.5, 1.25};
  for (int64_t i = 0; i < 8; ++i) {
    std::vector<double> e(2), mu(2), ls(2);
    for (int64_t j = 0; j < 2; ++j) {
      e[j] = eps[i][j].item<double>();
      mu[j] = mean[i][j].item<double>();
      ls[j] = log_std[i][j].item<double>();
      const double u = mu[j] + std::exp(ls[j]) * e[j];
      EXPECT_NEAR(sample.action[i][j].item<double>(), c[j] + s[j] * std::tanh(u), 1e-5);
      EXPECT_NEAR(sample.mean_action[i][j].item<double>(), c[j] + s[j] * std::tanh(mu[j]), 1e-5);
    }
    EXPECT_NEAR(sample.log_prob[i].item<double>(), closed_form_log_prob(e, ls, mu, s), 1e-4);
  }
}

TEST(SacLogProb, DensityOverTheActionBoxIntegratesToOne) {
  // One action in [−2, 3] (c = 0.5, s = 2.5); midpoint rule over a ∈ (−2, 3) with 200,000 cells.
  const double lo = -2.0, hi = 3.0, c = 0.5, s = 2.5, mu = 0.3, log_std = -0.5;
  const int64_t n = 200000;
  const double da = (hi - lo) / n;
  const auto opt = torch::TensorOptions().dtype(torch::kDouble);
  const auto a = torch::arange(n, opt).add_(0.5).mul_(da).add_(lo).view({n, 1});
  const auto u = torch::atanh((a - c) / s);
  const auto ls = torch::full({n, 1}, log_std, opt);
  const auto eps = (u - mu) / std::exp(log_std);
  const auto lp = GaussianPolicyImpl::squashed_log_prob(eps, ls, u, torch::full({1}, s, opt));
  EXPECT_NEAR(lp.exp().sum().item<double>() * da, 1.0, 1e-4);
}

TEST(SacLearner, TargetCriticMovesByTauTowardTheOnlineCritic) {
  seed_torch(1);
  auto cfg = small_config();
  cfg.tau = 0.05;
  SacLearner learner(5, 2, {}, {}, cfg, kCpu);
  {
    // Separate target and online critics so that the step τ·(θ − θ̄) is far above float rounding.
    torch::NoGradGuard no_grad;
    for (auto& p : learner.target_critic()->parameters()) p.add_(torch::randn_like(p) * 0.1);
  }
  const auto before = clone_all(learner.target_critic()->parameters());
  learner.update(random_batch(64, 5, 2, 2));
  const auto online = learner.critic()->parameters();
  const auto after = learner.target_critic()->parameters();
  double num = 0, den = 0;
  for (size_t i = 0; i < before.size(); ++i) {
    const auto expected = before[i].to(torch::kDouble) +
                          cfg.tau * (online[i].detach().to(torch::kDouble) - before[i].to(torch::kDouble));
    const auto moved = after[i].to(torch::kDouble) - before[i].to(torch::kDouble);
    const auto want = expected - before[i].to(torch::kDouble);
    // Float32 lerp: error ≤ a few ulps of |θ̄| ≈ 0.3 (≈ 1e-7), the steps are ≈ 5e-3.
    EXPECT_LT((after[i].to(torch::kDouble) - expected).abs().max().item<double>(), 1e-6) << "parameter " << i;
    num += (moved * want).sum().item<double>();
    den += want.square().sum().item<double>();
  }
  EXPECT_GT(den, 0.0);
  EXPECT_NEAR(num / den, 1.0, 1e-4);
}

TEST(SacLearner, ExtraPolicyLossGradientReachesThePolicy) {
  auto cfg = small_config();
  auto make = [&] {
    seed_torch(3);
    return std::make_unique<SacLearner>(6, 2, std::vector<double>{}, std::vector<double>{}, cfg, kCpu);
  };
  auto with = make(), without = make(), reference = make();
  const auto batch = random_batch(32, 6, 2, 4);
  const ExtraPolicyLoss extra = [](models::GaussianPolicy& p, const torch::Tensor& obs) {
    return 3.0 * p->mean_action(obs).square().mean();
  };
  // The extra loss and its gradient at the initial policy.
  const auto e = extra(reference->policy(), batch.obs);
  const auto g_ref = torch::autograd::grad({e}, reference->policy()->parameters());

  seed_torch(9);
  const auto s_with = with->update(batch, extra);
  seed_torch(9);
  const auto s_without = without->update(batch);
  EXPECT_NEAR(s_with.extra_loss.item<double>(), e.item<double>(), 1e-7);
  EXPECT_EQ(s_without.extra_loss.item<double>(), 0.0);
  EXPECT_EQ(s_with.policy_loss.item<double>(), s_without.policy_loss.item<double>());

  // The policy gradients of the two actor steps differ by exactly the extra loss's gradient.
  const auto pw = with->policy()->parameters(), pwo = without->policy()->parameters();
  double total = 0;
  for (size_t i = 0; i < pw.size(); ++i) {
    ASSERT_TRUE(pw[i].grad().defined());
    const auto diff = pw[i].grad() - pwo[i].grad();
    EXPECT_TRUE(torch::allclose(diff, g_ref[i], 1e-4, 1e-6)) << "parameter " << i;
    total += g_ref[i].abs().sum().item<double>();
  }
  EXPECT_GT(total, 1e-3);
  EXPECT_FALSE(all_equal(clone_all(pw), clone_all(pwo)));
}

TEST(SacLearner, ActorStepLeavesTheCriticGradientsAlone) {
  for (const bool direct : {true, false}) {
    auto cfg = small_config();
    cfg.direct_gradients = direct;
    auto make = [&] {
      seed_torch(5);
      return std::make_unique<SacLearner>(4, 3, std::vector<double>{}, std::vector<double>{}, cfg, kCpu);
    };
    auto plain = make(), through_critic = make();
    const auto batch = random_batch(32, 4, 3, 6);
    auto* critic_owner = through_critic.get();
    const ExtraPolicyLoss extra = [critic_owner](models::GaussianPolicy& p, const torch::Tensor& obs) {
      return -critic_owner->critic()->min_q(obs, p->mean_action(obs)).mean();
    };
    seed_torch(1);
    plain->update(batch);
    seed_torch(1);
    through_critic->update(batch, extra);
    // Critic gradients come from the critic step alone, even when the actor loss runs through it.
    const auto a = plain->critic()->parameters(), b = through_critic->critic()->parameters();
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_TRUE(a[i].grad().defined());
      EXPECT_TRUE(torch::equal(a[i].grad(), b[i].grad())) << "parameter " << i << " direct " << direct;
    }
    EXPECT_TRUE(all_equal(clone_all(a), clone_all(b))) << direct;
  }
}

TEST(SacLearner, TemperatureStepFollowsTheEntropyGap) {
  seed_torch(2);
  const auto cfg = small_config();
  SacLearner learner(3, 2, {}, {}, cfg, kCpu);
  EXPECT_EQ(learner.target_entropy(), -2.0);
  EXPECT_NEAR(learner.alpha(), 1.0, 1e-12);
  const double before = learner.log_alpha().item<double>();
  const auto stats = learner.update(random_batch(64, 3, 2, 3));
  EXPECT_NEAR(stats.alpha.item<double>(), 1.0, 1e-7);
  // Adam's first step moves log α by lr·sign(gradient); the gradient is H(π) − H̄.
  const double gap = stats.entropy.item<double>() - learner.target_entropy();
  ASSERT_GT(std::abs(gap), 1e-3);
  EXPECT_NEAR(learner.log_alpha().item<double>(), before - cfg.lr * (gap > 0 ? 1 : -1), 1e-8);

  auto fixed = small_config();
  fixed.learn_alpha = false;
  fixed.init_alpha = 0.2;
  fixed.target_entropy_auto = false;
  fixed.target_entropy = -0.5;
  SacLearner frozen(3, 2, {}, {}, fixed, kCpu);
  EXPECT_EQ(frozen.target_entropy(), -0.5);
  frozen.update(random_batch(64, 3, 2, 3));
  EXPECT_NEAR(frozen.alpha(), 0.2, 1e-7);
}

TEST(SacLearner, SameSeedGivesBitwiseIdenticalParameters) {
  std::vector<data::Batch> batches;
  for (int i = 0; i < 20; ++i) batches.push_back(random_batch(64, 5, 2, 100 + i));
  auto run = [&](uint64_t seed) {
    seed_torch(seed);
    SacLearner learner(5, 2, {-1.0, -3.0}, {1.0, 3.0}, small_config(), kCpu);
    for (const auto& b : batches) learner.update(b);
    return state_of(learner);
  };
  const auto a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << "tensor " << i;
  EXPECT_FALSE(all_equal(a, c));
}

TEST(SacLearner, LearnsTheOptimalActionOfAOneStepBandit) {
  // Reward −(a − 0.5)², every step terminal, observation irrelevant noise: the mean action must
  // reach 0.5 within 0.1 for every observation in [−2, 2].
  seed_torch(0);
  auto cfg = small_config(64);
  cfg.lr = 1e-3;
  cfg.batch_size = 128;
  SacLearner learner(1, 1, {-1.0}, {1.0}, cfg, kCpu);
  data::ReplayBuffer buffer(1, 1, 4096);
  Rng rng(0);
  for (int i = 0; i < 4096; ++i) {
    const double o = rng.normal(), a = rng.uniform(-1.0, 1.0), o2 = rng.normal();
    buffer.add(&o, &a, -(a - 0.5) * (a - 0.5), &o2, true);
  }
  const auto probe = torch::linspace(-2, 2, 33).view({33, 1});
  const double start_error = (learner.act(probe, true) - 0.5).abs().max().item<double>();
  for (int k = 0; k < 1500; ++k) learner.update(buffer.sample(cfg.batch_size, rng));
  const auto mean_action = learner.act(probe, true);
  const double error = (mean_action - 0.5).abs().max().item<double>();
  EXPECT_GT(start_error, 0.3);
  EXPECT_LT(error, 0.1) << "mean actions " << mean_action.view({-1});
  // The critic ranks the optimum above the opposite action.
  const auto q_best = learner.critic()->min_q(probe, torch::full({33, 1}, 0.5));
  const auto q_bad = learner.critic()->min_q(probe, torch::full({33, 1}, -0.5));
  EXPECT_TRUE((q_best > q_bad).all().item<bool>());
}

TEST(SacLearner, SaveLoadRoundTripRestoresEverything) {
  const auto cfg = small_config();
  const std::vector<double> lo{-1.0, -2.0}, hi{1.0, 2.0};
  seed_torch(1);
  SacLearner a(5, 2, lo, hi, cfg, kCpu);
  for (int i = 0; i < 5; ++i) a.update(random_batch(32, 5, 2, 10 + i));
  torch::serialize::OutputArchive out;
  a.save(out);
  std::stringstream stream;
  out.save_to(stream);

  seed_torch(2);
  SacLearner b(5, 2, lo, hi, cfg, kCpu);
  EXPECT_FALSE(all_equal(state_of(a), state_of(b)));
  torch::serialize::InputArchive in;
  in.load_from(stream);
  b.load(in);
  EXPECT_EQ(b.updates(), 5);
  EXPECT_TRUE(all_equal(state_of(a), state_of(b)));
  // Optimiser moments and step counts came along: the next update agrees bitwise.
  const auto batch = random_batch(32, 5, 2, 99);
  seed_torch(3);
  a.update(batch);
  seed_torch(3);
  b.update(batch);
  EXPECT_TRUE(all_equal(state_of(a), state_of(b)));
}

TEST(SacLearner, LoadIntoAnotherSizeIsAClearError) {
  const auto cfg = small_config();
  seed_torch(1);
  SacLearner a(5, 2, {}, {}, cfg, kCpu);
  torch::serialize::OutputArchive out;
  a.save(out);
  std::stringstream stream;
  out.save_to(stream);
  torch::serialize::InputArchive in;
  in.load_from(stream);

  SacLearner wider_obs(6, 2, {}, {}, cfg, kCpu);
  const auto untouched = state_of(wider_obs);
  try {
    wider_obs.load(in);
    FAIL() << "expected cdm::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("obs_dim 5"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(all_equal(untouched, state_of(wider_obs)));
  SacLearner wider_net(5, 2, {}, {}, small_config(64), kCpu);
  EXPECT_THROW(wider_net.load(in), Error);
  SacLearner other_box(5, 2, {-2.0, -2.0}, {2.0, 2.0}, cfg, kCpu);
  const auto box_state = state_of(other_box);
  EXPECT_THROW(other_box.load(in), Error);
  EXPECT_TRUE(all_equal(box_state, state_of(other_box)));
  torch::serialize::InputArchive empty;
  EXPECT_THROW(a.load(empty), Error);
}

TEST(SacLearner, ActStaysInTheBoxAndIsDeterministicInMeanMode) {
  seed_torch(4);
  SacLearner learner(3, 2, {-2.0, 0.0}, {2.0, 1.0}, small_config(), kCpu);
  const std::vector<double> obs{0.1, -0.4, 2.0};
  const auto a = learner.act(obs, true), b = learner.act(obs, true);
  EXPECT_EQ(a, b);
  const auto mean = learner.policy()->mean_action(torch::tensor({0.1f, -0.4f, 2.0f}).view({1, 3}));
  EXPECT_NEAR(a[0], mean[0][0].item<double>(), 1e-6);
  EXPECT_NEAR(a[1], mean[0][1].item<double>(), 1e-6);
  bool differs = false;
  for (int i = 0; i < 20; ++i) {
    const auto s = learner.act(obs, false);
    EXPECT_GE(s[0], -2.0);
    EXPECT_LE(s[0], 2.0);
    EXPECT_GE(s[1], 0.0);
    EXPECT_LE(s[1], 1.0);
    differs = differs || s != a;
  }
  EXPECT_TRUE(differs);
  EXPECT_THROW(learner.act(std::vector<double>{1.0}, true), Error);
}

TEST(SacLearner, RejectsMisshapenBatches) {
  seed_torch(0);
  SacLearner learner(3, 1, {}, {}, small_config(), kCpu);
  auto b = random_batch(8, 3, 1, 0);
  auto bad = b;
  bad.obs = torch::zeros({8, 4});
  EXPECT_THROW(learner.update(bad), Error);
  bad = b;
  bad.reward = torch::zeros({8, 1});
  EXPECT_THROW(learner.update(bad), Error);
  bad = b;
  bad.act = b.act.to(torch::kDouble);
  EXPECT_THROW(learner.update(bad), Error);
  EXPECT_EQ(learner.updates(), 0);
  const auto stats = learner.update(b);
  EXPECT_EQ(learner.updates(), 1);
  EXPECT_EQ(stats.q_loss.dim(), 0);
  EXPECT_TRUE(std::isfinite(stats.q_loss.item<double>()));
}

TEST(SacConfig, DefaultsRangesAndValidation) {
  SacConfig cfg;
  EXPECT_EQ(cfg.hidden_width, 256);
  EXPECT_EQ(cfg.hidden_layers, 2);
  EXPECT_EQ(cfg.lr, 3e-4);
  EXPECT_EQ(cfg.gamma, 0.99);
  EXPECT_EQ(cfg.tau, 0.005);
  EXPECT_EQ(cfg.batch_size, 256);
  const auto keys = config::keys(cfg);
  for (const char* k : {"hidden_width", "hidden_layers", "lr", "gamma", "tau", "batch_size", "init_alpha",
                        "learn_alpha", "target_entropy_auto", "target_entropy", "grad_clip", "log_std_min",
                        "log_std_max"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
  }
  EXPECT_THROW(config::apply_override(cfg, "tau=1.5"), ConfigError);
  EXPECT_THROW(config::apply_override(cfg, "gamma=1"), ConfigError);
  config::apply_override(cfg, "log_std_min=3");
  EXPECT_THROW(cfg.validate(), ConfigError);
  EXPECT_THROW(SacLearner(3, 1, {}, {}, cfg, kCpu), ConfigError);
}

TEST(SacLearner, GradientClippingBoundsTheStep) {
  // With a tiny clip norm the gradients left by the step have a global norm of at most that norm,
  // per network.
  seed_torch(6);
  auto cfg = small_config();
  cfg.grad_clip = 1e-3;
  SacLearner learner(3, 1, {}, {}, cfg, kCpu);
  const auto batch = random_batch(32, 3, 1, 1);
  learner.update(batch);
  double norm2 = 0;
  for (const auto& p : learner.policy()->parameters()) norm2 += p.grad().square().sum().item<double>();
  EXPECT_LE(std::sqrt(norm2), 1e-3 * (1 + 1e-5));
  norm2 = 0;
  for (const auto& p : learner.critic()->parameters()) norm2 += p.grad().square().sum().item<double>();
  EXPECT_LE(std::sqrt(norm2), 1e-3 * (1 + 1e-5));
  EXPECT_GT(norm2, 0.0);
}

}  // namespace
}  // namespace cdm::agents

namespace cdm::agents {
namespace {

TEST(SacLearner, BellmanTargetStopsAtTerminalTransitions) {
  // A terminal transition's target is its reward alone: y = r + γ(1 − d)·V(s') with d = 1.
  for (const double terminated : {1.0, 0.0}) {
    seed_torch(4);
    SacLearner learner(3, 1, {}, {}, small_config(), kCpu);
    {
      // Large target values, so that a bootstrapped term cannot hide in the rounding.
      torch::NoGradGuard no_grad;
      for (auto& p : learner.target_critic()->parameters()) p.add_(torch::randn_like(p) * 0.5);
    }
    auto b = random_batch(32, 3, 1, 5);
    b.terminated = torch::full({32}, terminated);
    torch::Tensor q;
    {
      torch::NoGradGuard no_grad;
      q = learner.critic()->forward(b.obs, b.act).to(torch::kDouble);
    }
    const double reward_only = ((q - b.reward.to(torch::kDouble)).square().mean() * 2.0).item<double>();
    const double q_loss = learner.update(b).q_loss.item<double>();
    if (terminated == 1.0) {
      EXPECT_NEAR(q_loss, reward_only, 1e-5 * reward_only);
    } else {
      EXPECT_GT(std::abs(q_loss - reward_only), 0.05 * reward_only);
    }
  }
}

// On a GPU the learner starts from the same parameters as on the CPU (initialised there, then moved),
// keeps every parameter and log α on the device and updates them to finite values.
TEST(SacLearner, UpdatesOnTheGpu_CUDA) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA device";
  const torch::Device cuda(torch::kCUDA, 0);
  seed_torch(5);
  SacLearner cpu(4, 2, {}, {}, small_config(), kCpu);
  seed_torch(5);
  SacLearner gpu(4, 2, {}, {}, small_config(), cuda);
  const auto a = state_of(cpu), b = state_of(gpu);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(b[i].device().is_cuda()) << i;
    EXPECT_TRUE(torch::equal(a[i], b[i].cpu())) << i;
  }
  auto batch = random_batch(64, 4, 2, 3);
  batch.obs = batch.obs.to(cuda);
  batch.act = batch.act.to(cuda);
  batch.reward = batch.reward.to(cuda);
  batch.next_obs = batch.next_obs.to(cuda);
  batch.terminated = batch.terminated.to(cuda);
  {
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(torch::allclose(cpu.policy()->mean_action(batch.obs.cpu()),
                                gpu.policy()->mean_action(batch.obs).cpu(), 1e-5, 1e-6));
  }
  for (int i = 0; i < 5; ++i) {
    const auto stats = gpu.update(batch);
    EXPECT_TRUE(std::isfinite(stats.q_loss.item<double>()));
  }
  const auto after = state_of(gpu);
  for (size_t i = 0; i < after.size(); ++i) {
    EXPECT_TRUE(after[i].device().is_cuda()) << i;
    EXPECT_TRUE(torch::isfinite(after[i]).all().item<bool>()) << i;
  }
  EXPECT_FALSE(all_equal(b, after));
}

// The direct gradients (no autograd) against autograd's: same losses, gradients, steps and random
// stream, over several updates, with a deeper policy, an action box, gradient clipping, terminal
// transitions, a log-std output held beyond its clamp on one action dimension, and in the last two
// updates an extra policy loss that draws random numbers and runs through the critic.
TEST(SacLearner, DirectGradientsEqualAutogradsOverSeveralUpdates) {
  auto cfg = small_config(24);
  cfg.hidden_layers = 3;
  cfg.grad_clip = 0.5;
  const std::vector<double> lo{-2.0, 0.0, -1.0}, hi{2.0, 3.0, 1.0};
  auto make = [&](bool direct) {
    auto c = cfg;
    c.direct_gradients = direct;
    seed_torch(11);
    auto l = std::make_unique<SacLearner>(5, 3, lo, hi, c, kCpu);
    torch::NoGradGuard no_grad;
    // The last layer's bias of log-std dimension 2 far above log_std_max: the clamp's zero gradient.
    auto& bias = l->policy()->net()->children().back()->as<torch::nn::Linear>()->bias;
    bias[3 + 2].fill_(5.0);
    return l;
  };
  auto with = make(true), without = make(false);
  auto extra_for = [](SacLearner* owner) -> ExtraPolicyLoss {
    return [owner](models::GaussianPolicy& p, const torch::Tensor& obs) {
      const auto noisy = obs + 0.1 * torch::randn_like(obs);
      return 0.3 * p->mean_action(noisy).square().mean() - 0.01 * owner->critic()->min_q(obs, p->sample(obs).action).mean();
    };
  };
  for (int step = 0; step < 4; ++step) {
    const auto batch = random_batch(48, 5, 3, 20 + step);
    const bool extra = step >= 2;
    seed_torch(100 + step);
    const auto a = extra ? with->update(batch, extra_for(with.get())) : with->update(batch);
    const auto draw_a = torch::randn({4});
    seed_torch(100 + step);
    const auto b = extra ? without->update(batch, extra_for(without.get())) : without->update(batch);
    const auto draw_b = torch::randn({4});
    EXPECT_TRUE(torch::equal(draw_a, draw_b)) << "the two paths consumed the random stream differently";
    EXPECT_NEAR(a.q_loss.item<double>(), b.q_loss.item<double>(), 1e-4 * (1 + std::abs(b.q_loss.item<double>())));
    EXPECT_NEAR(a.policy_loss.item<double>(), b.policy_loss.item<double>(), 1e-4);
    EXPECT_NEAR(a.entropy.item<double>(), b.entropy.item<double>(), 1e-4);
    EXPECT_NEAR(a.extra_loss.item<double>(), b.extra_loss.item<double>(), 1e-5);
    if (!extra) {
      EXPECT_EQ(a.extra_loss.item<double>(), 0.0);
    }
    const auto pa = with->policy()->parameters(), pb = without->policy()->parameters();
    const auto ca = with->critic()->parameters(), cb = without->critic()->parameters();
    for (size_t i = 0; i < pa.size(); ++i) {
      EXPECT_TRUE(torch::allclose(pa[i].grad(), pb[i].grad(), 1e-4, 1e-6)) << "policy grad " << i << " step " << step;
      EXPECT_TRUE(torch::allclose(pa[i], pb[i], 1e-4, 1e-6)) << "policy " << i << " step " << step;
    }
    for (size_t i = 0; i < ca.size(); ++i) {
      EXPECT_TRUE(torch::allclose(ca[i].grad(), cb[i].grad(), 1e-4, 1e-6)) << "critic grad " << i << " step " << step;
      EXPECT_TRUE(torch::allclose(ca[i], cb[i], 1e-4, 1e-6)) << "critic " << i << " step " << step;
    }
    EXPECT_TRUE(torch::allclose(with->log_alpha(), without->log_alpha(), 1e-5, 1e-6));
  }
  // The clamped dimension's raw log-std received no gradient on either path.
  const auto& grad = with->policy()->net()->children().back()->as<torch::nn::Linear>()->bias.grad();
  EXPECT_EQ(grad[3 + 2].item<double>(), 0.0);
}

// A direct update with two hidden layers is 45 products, all through nn::sgemm (docs/performance.md's count):
// 25 in the critic step (policy, target critics and critics forward; the critics' weight and hidden
// gradients), 20 in the actor step (forward; the critics' input gradients; the policy's gradients).
TEST(SacLearner, ADirectUpdateIsFortyFiveProducts) {
  if (!nn::onednn_available()) GTEST_SKIP() << "the recorder sees oneDNN's products only";
  seed_torch(13);
  SacLearner learner(3, 1, {}, {}, small_config(), kCpu);
  const auto batch = random_batch(16, 3, 1, 2);
  learner.update(batch);
  nn::GemmRecorder recorder;
  learner.update(batch);
  EXPECT_EQ(recorder.calls().size(), 45u);
  for (const auto& call : recorder.calls()) EXPECT_EQ(call.batch, 1);
}

// Networks in float64 take the autograd path.
TEST(SacLearner, DirectGradientsApplyOnlyToFloatCpuNetworks) {
  seed_torch(12);
  SacLearner learner(3, 1, {}, {}, small_config(), kCpu);
  EXPECT_TRUE(SacDirectGradients::supports(learner.policy(), learner.critic(), learner.target_critic()));
  learner.policy()->to(torch::kDouble);
  EXPECT_FALSE(SacDirectGradients::supports(learner.policy(), learner.critic(), learner.target_critic()));
}

}  // namespace
}  // namespace cdm::agents
