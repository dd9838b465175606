#include "experiments/certify.h"

#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cdm/agents/algorithm.h"
#include "cdm/contraction/certificate.h"
#include "experiments/algorithms.h"
#include "experiments/evaluation_record.h"
#include "experiments/run.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

fs::path train_tiny(const fs::path& dir, const std::string& algo) {
  experiments::RunOptions o;
  o.out_dir = dir.string();
  o.progress = false;
  auto cfg = test::tiny_config("pendulum", algo);
  cfg.steps = 500;
  experiments::train_run(cfg, o);
  return dir;
}

// The algorithm of a run directory at its latest checkpoint, built from `cfg` (the run's config,
// possibly changed: the network sizes must stay the checkpoint's).
std::unique_ptr<agents::Algorithm> loaded(const fs::path& dir, const agents::RunConfig& cfg) {
  auto agent = experiments::make_algorithm(cfg.algo, cfg, torch::kCPU);
  agents::load_checkpoint(*agent, experiments::checkpoint_path(dir.string()));
  return agent;
}

experiments::CertifyOptions small_options() {
  experiments::CertifyOptions o;
  o.samples = 300;
  o.horizon = 8;
  o.basin_starts = 20;
  o.pairs = 10;
  o.directions = 4;
  return o;
}

// "return -123.45 ± 6.78" of `cdm eval`'s output.
std::string returned(const std::string& out) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(out, m, std::regex("return (-?[0-9.]+ ± [0-9.]+)")));
  return m.size() > 1 ? m[1].str() : "";
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

void expect_proportion(const nlohmann::json& p, int64_t samples) {
  EXPECT_EQ(p["samples"].get<int64_t>(), samples);
  const double f = p["fraction"].get<double>();
  EXPECT_GE(f, 0.0);
  EXPECT_LE(f, 1.0);
  EXPECT_LE(p["ci95"][0].get<double>(), f);
  EXPECT_GE(p["ci95"][1].get<double>(), f);
}

}  // namespace

TEST(Certify, CdmRunGetsEveryPartOfTheCertificate) {
  cdm::test::TempDir tmp;
  const auto dir = train_tiny(tmp.path() / "run", "cdm");
  const auto c = experiments::certify_run(dir.string(), small_options());
  ASSERT_TRUE(fs::exists(dir / "certificate.json"));
  const auto j = read_json(dir / "certificate.json");
  EXPECT_EQ(j["metric"], "learned");
  EXPECT_TRUE(j["model"].get<bool>());
  for (const char* where : {"replay_buffer", "box"}) {
    for (const char* what : {"random_direction", "worst_of_sampled_directions", "exact_worst_direction"}) {
      expect_proportion(j["one_step"][where][what], 300);
    }
    // The exact worst case holds at no more states than any sampled one.
    EXPECT_LE(j["one_step"][where]["exact_worst_direction"]["successes"].get<int64_t>(),
              j["one_step"][where]["worst_of_sampled_directions"]["successes"].get<int64_t>());
  }
  EXPECT_EQ(j["decay"]["model_mean_energy_ratio"].size(), 9u);
  EXPECT_EQ(j["decay"]["true_env_mean_energy_ratio"].size(), 9u);
  EXPECT_DOUBLE_EQ(j["decay"]["alpha_2t"][1].get<double>(), std::pow(j["alpha"].get<double>(), 2));
  EXPECT_TRUE(std::isfinite(j["decay"]["true_env_fit"]["lambda"].get<double>()));
  expect_proportion(j["basin"]["reset_width_x1"], 20);
  expect_proportion(j["basin"]["reset_width_x2"], 20);
  const auto& t2 = j["theorem2"];
  EXPECT_GT(t2["m"].get<double>(), 0.0);
  EXPECT_GE(t2["M_bar"].get<double>(), t2["m"].get<double>());
  EXPECT_LE(t2["M_bar"].get<double>(), 10.0 * (1 + 1e-5));  // the metric's default bound
  EXPECT_EQ(t2["model_error"]["held_out_transitions"].get<int64_t>(), 10 * 8);
  EXPECT_GT(t2["bound_with_max_error"].get<double>(), 0.0);
  EXPECT_THAT(c.table(), HasSubstr("exact worst direction"));
}

// Reacher's episodes last 50 steps, the default horizon: the state the time limit's step reaches is
// real, so the pairs are still measured at T.
TEST(Certify, TrueDecayCountsTheStateTheTimeLimitsStepReaches) {
  cdm::test::TempDir tmp;
  const auto dir = train_tiny(tmp.path() / "run", "cdm");
  auto o = small_options();
  o.horizon = 8;
  // Episodes of exactly the horizon: every pair ends by truncation at its 8th step.
  auto cfg = experiments::load_run_config(dir.string());
  cfg.env.max_episode_steps = 8;
  const auto agent = loaded(dir, cfg);
  const auto c = experiments::certify(*agent, cfg, o);
  ASSERT_EQ(c.true_decay.count.size(), 9u);
  EXPECT_EQ(c.true_decay.count[8], o.pairs);
  EXPECT_TRUE(std::isfinite(c.true_decay.mean_ratio[8]));
}

TEST(Certify, SacRunIsCertifiedUnderTheEuclideanMetricWithoutModelParts) {
  cdm::test::TempDir tmp;
  const auto dir = train_tiny(tmp.path() / "run", "sac");
  experiments::certify_run(dir.string(), small_options());
  const auto j = read_json(dir / "certificate.json");
  EXPECT_EQ(j["metric"], "identity");
  EXPECT_FALSE(j["model"].get<bool>());
  EXPECT_FALSE(j.contains("one_step"));
  EXPECT_FALSE(j["decay"].contains("model_mean_energy_ratio"));
  EXPECT_DOUBLE_EQ(j["theorem2"]["m"].get<double>(), 1.0);
  expect_proportion(j["basin"]["reset_width_x1"], 20);
}

TEST(Certify, MbpoAndTd3AreCertifiedUnderTheEuclideanMetricAndTakeObservationNoise) {
  for (const std::string algo : {"mbpo", "td3"}) {
    cdm::test::TempDir tmp;
    const auto dir = train_tiny(tmp.path() / "run", algo);
    experiments::certify_run(dir.string(), small_options());
    const auto j = read_json(dir / "certificate.json");
    EXPECT_EQ(j["metric"], "identity") << algo;
    // MBPO's model (the elites' mean) gets the model parts; TD3 has none.
    EXPECT_EQ(j["model"].get<bool>(), algo == "mbpo") << algo;
    if (algo == "mbpo") {
      expect_proportion(j["one_step"]["replay_buffer"]["exact_worst_direction"], 300);
      EXPECT_EQ(j["decay"]["model_mean_energy_ratio"].size(), 9u);
      EXPECT_GT(j["theorem2"]["model_error"]["held_out_transitions"].get<int64_t>(), 0);
    }
    EXPECT_TRUE(std::isfinite(j["decay"]["true_env_fit"]["lambda"].get<double>())) << algo;
    expect_proportion(j["basin"]["reset_width_x1"], 20);
    const auto noisy = cdm::test::run_cli({"eval", "--run", dir.string(), "--episodes", "2", "--obs-noise", "0.1"});
    EXPECT_EQ(noisy.code, 0) << algo << ": " << noisy.err;
  }
  cdm::test::TempDir tmp;
  const auto ppo = train_tiny(tmp.path() / "ppo", "ppo");
  const auto r = cdm::test::run_cli({"certify", "--run", ppo.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("ppo offers no closed loop"));
}

// MBPO's closed-loop Jacobian (double backward through the elites' mean) against central
// differences of x -> f(x, pi(x)).
TEST(Certify, MbposClosedLoopJacobianMatchesFiniteDifferences) {
  cdm::test::TempDir tmp;
  const auto dir = train_tiny(tmp.path() / "run", "mbpo");
  const auto cfg = experiments::load_run_config(dir.string());
  const auto agent = loaded(dir, cfg);
  const auto view = agent->closed_loop_view();
  const auto x = view.states.slice(0, 0, 4).to(torch::kFloat);
  const auto lin =
      contraction::closed_loop_jacobian(view.model, view.policy, {{}, view.policy_tangent}, x);
  const auto step = [&](const torch::Tensor& s) {
    torch::NoGradGuard no_grad;
    return view.model(s, view.policy(s))[0].to(torch::kDouble);
  };
  constexpr double h = 1e-2;
  for (int64_t i = 0; i < x.size(1); ++i) {
    auto e = torch::zeros_like(x);
    e.select(-1, i).fill_(h);
    const auto column = (step(x + e) - step(x - e)) / (2 * h);
    EXPECT_TRUE(torch::allclose(lin.jacobian.select(-1, i), column, 2e-2, 2e-2))
        << "column " << i << ": " << lin.jacobian.select(-1, i) << " vs " << column;
  }
}

TEST(Certify, CommandPrintsTheTableAndRejectsBadInput) {
  cdm::test::TempDir tmp;
  const auto dir = train_tiny(tmp.path() / "run", "cdm");
  auto r = cdm::test::run_cli({"certify", "--run", dir.string(), "--samples", "100", "--horizon", "5",
                                  "--basin-starts", "10", "--pairs", "5"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("basin, reset width x2"));
  EXPECT_THAT(r.out, HasSubstr("certificate.json"));
  r = cdm::test::run_cli({"certify", "--run", (tmp.path() / "missing").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("not a run directory"));
  r = cdm::test::run_cli({"certify", "--run", dir.string(), "--samples", "0"});
  EXPECT_NE(r.code, 0);
}

TEST(Certify, GoalSetsNameTheirEquilibria) {
  const auto p = experiments::goal_set("pendulum");
  ASSERT_TRUE(p);
  const double up[] = {1.0, 0.0, 0.0}, down[] = {-1.0, 0.0, 0.0}, spinning[] = {1.0, 0.0, 3.0};
  EXPECT_TRUE(p->contains(up));
  EXPECT_FALSE(p->contains(down));
  EXPECT_FALSE(p->contains(spinning));
  EXPECT_GT(p->hold, 0);
  EXPECT_TRUE(experiments::goal_set("cartpole_continuous"));
  EXPECT_FALSE(experiments::goal_set("half_cheetah"));
}

TEST(Eval, ObservationAndModelNoise) {
  cdm::test::TempDir tmp;
  const auto dir = train_tiny(tmp.path() / "run", "cdm");
  const auto clean = cdm::test::run_cli({"eval", "--run", dir.string(), "--episodes", "2"});
  ASSERT_EQ(clean.code, 0) << clean.err;
  const auto noisy = cdm::test::run_cli({"eval", "--run", dir.string(), "--episodes", "2", "--obs-noise", "0.5"});
  ASSERT_EQ(noisy.code, 0) << noisy.err;
  EXPECT_THAT(noisy.out, HasSubstr("observation noise 0.5 std"));
  // The same start states, perturbed observations: other returns.
  EXPECT_NE(returned(clean.out), returned(noisy.out));
  const auto model = cdm::test::run_cli({"eval", "--run", dir.string(), "--model-noise", "0.1"});
  EXPECT_EQ(model.code, 1);
  EXPECT_THAT(model.err, HasSubstr("acts without its model"));
  EXPECT_THAT(model.err, HasSubstr("--set model.noise=0.1"));
}

TEST(Eval, RecordKeepsOneEntryPerConditionBesideTheRun) {
  cdm::test::TempDir tmp;
  const auto dir = train_tiny(tmp.path() / "run", "cdm");
  const auto clean = cdm::test::run_cli({"eval", "--run", dir.string(), "--episodes", "3", "--record"});
  ASSERT_EQ(clean.code, 0) << clean.err;
  EXPECT_THAT(clean.out, HasSubstr("recorded in"));
  EXPECT_THAT(clean.out, HasSubstr("(no noise, 3 episodes)"));
  const auto noisy =
      cdm::test::run_cli({"eval", "--run", dir.string(), "--episodes", "3", "--obs-noise", "0.5", "--record"});
  ASSERT_EQ(noisy.code, 0) << noisy.err;
  // The same condition again replaces its entry.
  ASSERT_EQ(cdm::test::run_cli({"eval", "--run", dir.string(), "--episodes", "3", "--record"}).code, 0);
  const auto records = experiments::read_evaluations(dir.string());
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].condition(), "no noise, 3 episodes");
  EXPECT_EQ(records[1].condition(), "obs noise 0.5, 3 episodes");
  EXPECT_EQ(records[0].env_steps, 500);
  EXPECT_TRUE(records[0].run_seed);
  ASSERT_EQ(records[1].returns.size(), 3u);
  EXPECT_EQ(returned(noisy.out), fmt::format("{:.2f} ± {:.2f}", records[1].mean, records[1].std));
  // Without --record nothing is written.
  const auto before = read_json(dir / "evaluations.json");
  ASSERT_EQ(cdm::test::run_cli({"eval", "--run", dir.string(), "--episodes", "2"}).code, 0);
  EXPECT_EQ(read_json(dir / "evaluations.json"), before);
}

TEST(Certify, LearnedCcmIsCertifiedUnderTheInverseOfItsDualMetric) {
  cdm::test::TempDir tmp;
  const auto dir = train_tiny(tmp.path() / "run", "learned_ccm");
  const auto cfg = experiments::load_run_config(dir.string());
  const auto agent = loaded(dir, cfg);
  const auto view = agent->closed_loop_view();
  const auto x = view.states.slice(0, 0, 8);
  const auto& ccm = dynamic_cast<baselines::LearnedCcm&>(*agent);
  const auto W = const_cast<baselines::LearnedCcm&>(ccm).metric()->forward(x).to(torch::kDouble);
  EXPECT_TRUE(torch::allclose(torch::matmul(view.metric(x), W), torch::eye(x.size(1), torch::kDouble).expand_as(W),
                              1e-8, 1e-8));
  const auto c = experiments::certify(*agent, cfg, small_options());
  EXPECT_EQ(c.metric, "learned");
  ASSERT_TRUE(c.one_step_buffer);
  EXPECT_EQ(c.one_step_buffer->exact_worst.trials, 300);
}
