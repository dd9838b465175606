#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/cuda.h>

#include "cdm/agents/cdm_agent.h"
#include "experiments/algorithms.h"
#include "tests/support/error_of.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using agents::CdmAgent;
using ::testing::HasSubstr;
using test::error_of;

namespace {

// A CDM agent made through the registry.
struct Cdm {
  std::unique_ptr<agents::Algorithm> algorithm;
  CdmAgent& agent;
  explicit Cdm(const agents::RunConfig& c, torch::Device device = torch::kCPU)
      : algorithm(experiments::make_algorithm("cdm", c, device)),
        agent(dynamic_cast<CdmAgent&>(*algorithm)) {}
  CdmAgent* operator->() { return &agent; }
};

std::vector<torch::Tensor> all_parameters(CdmAgent& a) {
  std::vector<torch::Tensor> out;
  for (auto& p : a.learner().policy()->parameters()) out.push_back(p.detach().clone());
  for (auto& p : a.learner().critic()->parameters()) out.push_back(p.detach().clone());
  for (auto& p : a.learner().target_critic()->parameters()) out.push_back(p.detach().clone());
  for (auto& p : a.model()->parameters()) out.push_back(p.detach().clone());
  for (auto& b : a.model()->buffers()) out.push_back(b.detach().clone());
  for (auto& p : a.metric()->parameters()) out.push_back(p.detach().clone());
  return out;
}


}  // namespace

TEST(CdmAgent, IterationsAdvanceCountersAndReportLosses) {
  Cdm c(test::tiny_config());
  auto& agent = c.agent;
  auto s = agent.iterate();
  EXPECT_EQ(s.env_steps, 100);
  EXPECT_TRUE(std::isnan(s.value("dynamics_loss")));  // still warming up
  agent.iterate();
  s = agent.iterate();
  EXPECT_EQ(s.iteration, 3);
  EXPECT_EQ(agent.env_steps(), 300);
  EXPECT_TRUE(std::isfinite(s.value("dynamics_loss")));
  EXPECT_TRUE(std::isfinite(s.value("metric_loss")));
  EXPECT_GE(s.value("contraction_rate"), 0.0);
  EXPECT_LE(s.value("contraction_rate"), 1.0);
  EXPECT_GE(s.value("metric_condition"), 1.0);
  s = agent.iterate();
  EXPECT_TRUE(std::isfinite(s.value("q_loss")));
  EXPECT_TRUE(std::isfinite(s.value("stability_loss")));
  EXPECT_GT(s.value("stability_loss"), 0.0);
  ASSERT_EQ(s.values.size(), agent.stat_columns().size());
  for (size_t i = 0; i < s.values.size(); ++i) EXPECT_EQ(s.values[i].first, agent.stat_columns()[i]);
  EXPECT_EQ(s.value("beta_stab"), agent.beta_stab());
  EXPECT_GT(s.value("metric_lambda_min"), 0.0);
  EXPECT_LE(s.value("metric_lambda_max"), agent.settings().metric.max_eigenvalue);
  EXPECT_GE(s.value("metric_lambda_max"), s.value("metric_lambda_min"));
  // Evaluation is a function of its seed: the same seed repeats every return, another changes them.
  const auto ev = agent.evaluate(2, 7);
  ASSERT_EQ(ev.returns.size(), 2u);
  EXPECT_EQ(agent.evaluate(2, 7).returns, ev.returns);
  EXPECT_NE(agent.evaluate(2, 8).returns, ev.returns);
  EXPECT_NEAR(ev.mean, 0.5 * (ev.returns[0] + ev.returns[1]), 1e-9);
}

TEST(CdmAgent, ThePaperLiteralOpenLoopTermTrainsAndLeavesThePolicyToSac) {
  // The literal reading (open-loop finite-difference displacements, Eq. 16's difference form): the
  // stability term does not depend on the policy, so it adds no gradient to the policy update
  // (the direct-gradient SAC update once failed here asking autograd for one).
  for (const bool direct : {true, false}) {
    SCOPED_TRACE(direct);
    auto cfg = test::tiny_config();
    auto& set = cfg.settings<agents::CdmSettings>();
    set.displacement.loop = "open";
    set.displacement.method = "finite_difference";
    set.contraction.form = "difference";
    set.sac.direct_gradients = direct;
    Cdm c(cfg);
    agents::IterationStats s;
    for (int i = 0; i < 5; ++i) s = c.agent.iterate();
    EXPECT_EQ(c.agent.env_steps(), 500);
    EXPECT_TRUE(std::isfinite(s.value("stability_loss")));
    EXPECT_TRUE(std::isfinite(s.value("policy_loss")));
  }
}

TEST(CdmAgent, BetaStabAdaptsOnlyOnceTheStabilityTermIsActive) {
  Cdm c(test::tiny_config());
  auto& agent = c.agent;
  const double init = agent.settings().stability.beta_stab_init;
  agents::EvalResult r;
  for (int i = 0; i < 2; ++i) {
    const auto s = agent.iterate();  // warm-up: random actions, no model
    EXPECT_EQ(s.value("beta_stab"), 0.0);
    EXPECT_TRUE(std::isnan(s.value("stability_loss")));
    r.mean = -1000.0 * (i + 1);  // a falling return would raise beta_stab
    agent.after_evaluation(r);
    EXPECT_EQ(agent.beta_stab(), init);
  }
  agent.iterate();  // ends the warm-up and fits the model
  r.mean = -500.0;
  agent.after_evaluation(r);  // the reference
  EXPECT_EQ(agent.beta_stab(), init);
  r.mean = -600.0;
  agent.after_evaluation(r);
  EXPECT_DOUBLE_EQ(agent.beta_stab(), init * agent.settings().stability.increase);
  const auto s = agent.iterate();
  EXPECT_EQ(s.value("beta_stab"), agent.beta_stab());
}

TEST(CdmAgent, StabilityTermJoinsOnlyEveryKthUpdate) {
  auto config = test::tiny_config();
  // No SAC update of the fourth iteration has a count divisible by it.
  config.settings<agents::CdmSettings>().schedule.stability_every = 1000;
  Cdm c(config);
  auto& agent = c.agent;
  for (int i = 0; i < 3; ++i) agent.iterate();
  const int64_t before = agent.learner().updates();
  const auto s = agent.iterate();
  ASSERT_GT(agent.learner().updates(), before);
  ASSERT_LT(agent.learner().updates(), 1000);
  EXPECT_TRUE(std::isfinite(s.value("q_loss")));
  // The term joined no update: no loss, and the logged weight is the one applied, none.
  EXPECT_TRUE(std::isnan(s.value("stability_loss")));
  EXPECT_EQ(s.value("beta_stab"), 0.0);
}

TEST(CdmAgent, StabilityWeightLoggedWithEveryKIsTheAppliedOne) {
  auto config = test::tiny_config();
  config.settings<agents::CdmSettings>().schedule.stability_every = 3;
  Cdm c(config);
  auto& agent = c.agent;
  for (int i = 0; i < 3; ++i) agent.iterate();
  const double weight = agent.beta_stab();
  const auto s = agent.iterate();
  EXPECT_EQ(s.value("beta_stab"), weight);
  EXPECT_GT(s.value("stability_loss"), 0.0);
  // The logged loss is the mean of the weighted term over the updates it joined: it scales with
  // the weight (the same run with twice the weight logs twice the loss, up to the trajectories'
  // divergence, which one iteration of identical seeds does not reach before the term first acts).
  auto doubled = config;
  doubled.settings<agents::CdmSettings>().stability.beta_stab_init = 2 * weight;
  Cdm d(doubled);
  for (int i = 0; i < 3; ++i) d->iterate();
  const auto sd = d->iterate();
  EXPECT_EQ(sd.value("beta_stab"), 2 * weight);
  EXPECT_GT(sd.value("stability_loss"), 1.2 * s.value("stability_loss"));
}

TEST(CdmAgent, CheckpointRoundTripRestoresEverything) {
  cdm::test::TempDir dir;
  const std::string path = (dir.path() / "a.pt").string();
  Cdm ca(test::tiny_config());
  auto& a = ca.agent;
  for (int i = 0; i < 4; ++i) a.iterate();
  agents::EvalResult r;
  r.mean = -500;
  a.after_evaluation(r);
  r.mean = -600;
  a.after_evaluation(r);
  agents::save_checkpoint(a, path);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  Cdm cb(test::tiny_config());
  auto& b = cb.agent;
  agents::load_checkpoint(b, path);
  EXPECT_EQ(b.env_steps(), a.env_steps());
  EXPECT_EQ(b.iteration(), a.iteration());
  ASSERT_NE(a.beta_stab(), a.settings().stability.beta_stab_init);  // the evaluations above moved it
  EXPECT_EQ(b.beta_stab(), a.beta_stab());
  EXPECT_EQ(b.replay().size(), a.replay().size());
  const auto pa = all_parameters(a), pb = all_parameters(b);
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i])) << i;
  // Training continues from the restored counters.
  const auto sb = b.iterate();
  EXPECT_EQ(sb.env_steps, 500);
  EXPECT_EQ(sb.iteration, 5);
}

TEST(CdmAgent, InterruptedCheckpointWriteKeepsThePreviousOne) {
  cdm::test::TempDir dir;
  const std::string path = (dir.path() / "a.pt").string();
  Cdm a(test::tiny_config());
  for (int i = 0; i < 3; ++i) a->iterate();
  agents::save_checkpoint(a.agent, path);
  // A write killed half-way leaves only a partial temporary file.
  {
    std::ofstream tmp(path + ".tmp", std::ios::binary);
    tmp << "PK\x03\x04 partial";
  }
  Cdm b(test::tiny_config());
  agents::load_checkpoint(b.agent, path);
  EXPECT_EQ(b->env_steps(), 300);
  // The next save replaces the stale temporary file.
  b->iterate();
  agents::save_checkpoint(b.agent, path);
  Cdm c(test::tiny_config());
  agents::load_checkpoint(c.agent, path);
  EXPECT_EQ(c->env_steps(), 400);
}

TEST(CdmAgent, CorruptOrMismatchedCheckpointIsAClearError) {
  cdm::test::TempDir dir;
  const std::string path = (dir.path() / "a.pt").string();
  Cdm a(test::tiny_config());
  a->iterate();
  agents::save_checkpoint(a.agent, path);
  Cdm other_env(test::tiny_config("cartpole_continuous"));
  EXPECT_THAT(error_of([&] { agents::load_checkpoint(other_env.agent, path); }), HasSubstr("does not match"));
  auto wide = test::tiny_config();
  wide.settings<agents::CdmSettings>().model.hidden = 64;
  Cdm other_size(wide);
  EXPECT_THAT(error_of([&] { agents::load_checkpoint(other_size.agent, path); }), HasSubstr("does not match"));
  {
    std::ofstream f((dir.path() / "bad.pt").string(), std::ios::binary);
    f << "not a checkpoint at all";
  }
  EXPECT_THAT(error_of([&] { agents::load_checkpoint(a.agent, (dir.path() / "bad.pt").string()); }),
              HasSubstr("corrupt"));
  EXPECT_THAT(error_of([&] { agents::load_checkpoint(a.agent, (dir.path() / "missing.pt").string()); }),
              HasSubstr("does not exist"));
  // Truncated file: its frame's length no longer matches.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  EXPECT_THAT(error_of([&] { agents::load_checkpoint(a.agent, path); }), HasSubstr("truncated"));
}

TEST(CdmAgent, NonFiniteParameterStopsTheRunNamingIt) {
  Cdm c(test::tiny_config());
  auto& agent = c.agent;
  for (int i = 0; i < 3; ++i) agent.iterate();
  {
    torch::NoGradGuard g;
    agent.learner().policy()->parameters()[0].view({-1})[0] = NAN;
  }
  const auto msg = error_of([&] { agent.iterate(); });
  EXPECT_THAT(msg, HasSubstr("policy"));
  EXPECT_THAT(msg, HasSubstr("not finite"));
  EXPECT_THAT(msg, HasSubstr("iteration 4"));
}

// Algorithm 1 on a GPU: every network stays on the device, the iterations report finite losses, and a
// checkpoint written there restores every parameter into a new agent on the device and into one on
// the CPU.
TEST(CdmAgent, TrainsAndResumesOnTheGpu_CUDA) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA device";
  const torch::Device cuda(torch::kCUDA, 0);
  auto config = test::tiny_config();
  config.device = "cuda";
  cdm::test::TempDir dir;
  const std::string path = (dir.path() / "gpu.pt").string();
  Cdm ca(config, cuda);
  agents::IterationStats s;
  for (int i = 0; i < 4; ++i) s = ca->iterate();
  for (const char* column : {"dynamics_loss", "metric_loss", "q_loss", "stability_loss"}) {
    EXPECT_TRUE(std::isfinite(s.value(column))) << column;
  }
  const auto pa = all_parameters(ca.agent);
  for (const auto& p : pa) EXPECT_TRUE(p.device().is_cuda());
  EXPECT_TRUE(std::isfinite(ca->evaluate(1, 3).mean));
  agents::save_checkpoint(ca.agent, path);
  Cdm cb(config, cuda);
  agents::load_checkpoint(cb.agent, path);
  const auto pb = all_parameters(cb.agent);
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_TRUE(pb[i].device().is_cuda()) << i;
    EXPECT_TRUE(torch::equal(pa[i], pb[i])) << i;
  }
  EXPECT_EQ(cb->iterate().env_steps, 500);
  // The same checkpoint into an agent on the CPU.
  auto cpu_config = test::tiny_config();
  Cdm cc(cpu_config);
  agents::load_checkpoint(cc.agent, path);
  const auto pc = all_parameters(cc.agent);
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_TRUE(pc[i].device().is_cpu()) << i;
    EXPECT_TRUE(torch::equal(pa[i].cpu(), pc[i])) << i;
  }
  EXPECT_EQ(cc->iterate().env_steps, 500);
}
