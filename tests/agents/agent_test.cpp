#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/agents/agent.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using agents::Agent;
using ::testing::HasSubstr;

namespace {

std::vector<torch::Tensor> all_parameters(Agent& a) {
  std::vector<torch::Tensor> out;
  for (auto& p : a.learner().policy()->parameters()) out.push_back(p.detach().clone());
  for (auto& p : a.learner().critic()->parameters()) out.push_back(p.detach().clone());
  for (auto& p : a.learner().target_critic()->parameters()) out.push_back(p.detach().clone());
  if (a.config().algo == "cdm") {
    for (auto& p : a.model()->parameters()) out.push_back(p.detach().clone());
    for (auto& b : a.model()->buffers()) out.push_back(b.detach().clone());
    for (auto& p : a.metric()->parameters()) out.push_back(p.detach().clone());
  }
  return out;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Agent, IterationsAdvanceCountersAndReportLosses) {
  Agent agent(test::tiny_config(), torch::kCPU);
  auto s = agent.iterate();
  EXPECT_EQ(s.env_steps, 100);
  EXPECT_TRUE(std::isnan(s.dynamics_loss));  // still warming up
  agent.iterate();
  s = agent.iterate();
  EXPECT_EQ(s.iteration, 3);
  EXPECT_EQ(agent.env_steps(), 300);
  EXPECT_TRUE(std::isfinite(s.dynamics_loss));
  EXPECT_TRUE(std::isfinite(s.metric_loss));
  EXPECT_GE(s.contraction_rate, 0.0);
  EXPECT_LE(s.contraction_rate, 1.0);
  EXPECT_GE(s.metric_condition, 1.0);
  s = agent.iterate();
  EXPECT_TRUE(std::isfinite(s.q_loss));
  EXPECT_TRUE(std::isfinite(s.stability_loss));
  EXPECT_GT(s.stability_loss, 0.0);
  const auto ev = agent.evaluate(2, 7);
  EXPECT_EQ(ev.returns.size(), 2u);
  EXPECT_LE(ev.mean, 0.0);
}

TEST(Agent, StabilityTermJoinsOnlyEveryKthUpdate) {
  auto c = test::tiny_config();
  c.schedule.stability_every = 1000;  // no SAC update of the fourth iteration has a count divisible by it
  Agent agent(c, torch::kCPU);
  for (int i = 0; i < 3; ++i) agent.iterate();
  const int64_t before = agent.learner().updates();
  const auto s = agent.iterate();
  ASSERT_GT(agent.learner().updates(), before);
  ASSERT_LT(agent.learner().updates(), 1000);
  EXPECT_TRUE(std::isfinite(s.q_loss));
  EXPECT_EQ(s.stability_loss, 0.0);  // with stability_every = 1 the same run gives > 0 (test above)
}

TEST(Agent, SacAlgoRunsWithoutModel) {
  Agent agent(test::tiny_config("cartpole_continuous", "sac"), torch::kCPU);
  for (int i = 0; i < 4; ++i) agent.iterate();
  EXPECT_EQ(agent.env_steps(), 400);
  EXPECT_EQ(agent.beta_stab(), 0.1);
}

TEST(Agent, CheckpointRoundTripRestoresEverything) {
  cdm::testing::TempDir dir;
  const std::string path = (dir.path() / "a.pt").string();
  Agent a(test::tiny_config(), torch::kCPU);
  for (int i = 0; i < 4; ++i) a.iterate();
  a.adapt_stability(-500);
  a.adapt_stability(-600);
  a.save(path);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  Agent b(test::tiny_config(), torch::kCPU);
  b.load(path);
  EXPECT_EQ(b.env_steps(), a.env_steps());
  EXPECT_EQ(b.iteration(), a.iteration());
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

TEST(Agent, InterruptedCheckpointWriteKeepsThePreviousOne) {
  cdm::testing::TempDir dir;
  const std::string path = (dir.path() / "a.pt").string();
  Agent a(test::tiny_config(), torch::kCPU);
  for (int i = 0; i < 3; ++i) a.iterate();
  a.save(path);
  // A write killed half-way leaves only a partial temporary file.
  {
    std::ofstream tmp(path + ".tmp", std::ios::binary);
    tmp << "PK\x03\x04 partial";
  }
  Agent b(test::tiny_config(), torch::kCPU);
  b.load(path);
  EXPECT_EQ(b.env_steps(), 300);
  // The next save replaces the stale temporary file.
  b.iterate();
  b.save(path);
  Agent c(test::tiny_config(), torch::kCPU);
  c.load(path);
  EXPECT_EQ(c.env_steps(), 400);
}

TEST(Agent, CorruptOrMismatchedCheckpointIsAClearError) {
  cdm::testing::TempDir dir;
  const std::string path = (dir.path() / "a.pt").string();
  Agent a(test::tiny_config(), torch::kCPU);
  a.iterate();
  a.save(path);
  Agent other_env(test::tiny_config("cartpole_continuous"), torch::kCPU);
  EXPECT_THAT(error_of([&] { other_env.load(path); }), HasSubstr("does not match"));
  auto wide = test::tiny_config();
  wide.model.hidden = 64;
  Agent other_size(wide, torch::kCPU);
  EXPECT_THAT(error_of([&] { other_size.load(path); }), HasSubstr("does not match"));
  {
    std::ofstream f((dir.path() / "bad.pt").string(), std::ios::binary);
    f << "not a checkpoint at all";
  }
  EXPECT_THAT(error_of([&] { a.load((dir.path() / "bad.pt").string()); }), HasSubstr("corrupt"));
  EXPECT_THAT(error_of([&] { a.load((dir.path() / "missing.pt").string()); }), HasSubstr("does not exist"));
  // Truncated file.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  EXPECT_THAT(error_of([&] { a.load(path); }), HasSubstr("corrupt"));
}

TEST(Agent, NonFiniteParameterStopsTheRunNamingIt) {
  Agent agent(test::tiny_config(), torch::kCPU);
  for (int i = 0; i < 3; ++i) agent.iterate();
  {
    torch::NoGradGuard g;
    agent.learner().policy()->parameters()[0].view({-1})[0] = NAN;
  }
  const auto msg = error_of([&] { agent.iterate(); });
  EXPECT_THAT(msg, HasSubstr("not finite"));
  EXPECT_THAT(msg, HasSubstr("iteration 4"));
}
