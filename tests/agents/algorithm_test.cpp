// The algorithm family through the registry: every algorithm trains, evaluates and round-trips a
// checkpoint; checkpoints are not interchangeable between algorithms.

#include <csignal>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/stop_signals.h"
#include "experiments/algorithms.h"
#include "tests/support/metrics_rows.h"
#include "tests/support/error_of.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using ::testing::HasSubstr;
using test::error_of;

namespace {


// A config small enough to train several iterations of any registered algorithm in seconds.
agents::RunConfig short_config(const std::string& algo) {
  auto c = test::tiny_config("pendulum", algo);
  c.steps = 400;
  return c;
}

}  // namespace

TEST(Registry, ListsEveryAlgorithm) {
  const auto names = experiments::algorithm_names();
  // The built-in ones first (a test may have registered more after them).
  ASSERT_GE(names.size(), 8u);
  EXPECT_EQ(names[0], "cdm");
  EXPECT_EQ(names[1], "sac");
  EXPECT_EQ(names[2], "mbpo");
  EXPECT_EQ(names[3], "pets");
  EXPECT_EQ(names[4], "td3");
  EXPECT_EQ(names[5], "ppo");
  EXPECT_EQ(names[6], "cpo");
  EXPECT_EQ(names[7], "learned_ccm");
  for (const auto& e : experiments::algorithms()) EXPECT_FALSE(e.description.empty()) << e.name;
  const auto msg = error_of([] { experiments::make_run_config("nosuch"); });
  EXPECT_THAT(msg, HasSubstr("unknown algorithm 'nosuch'"));
  EXPECT_THAT(msg, HasSubstr("cdm, sac, mbpo, pets, td3, ppo, cpo, learned_ccm"));
}

TEST(Registry, EveryAlgorithmTrainsAndRoundTripsACheckpoint) {
  cdm::test::TempDir dir;
  for (const auto& name : experiments::algorithm_names()) {
    SCOPED_TRACE(name);
    const auto config = short_config(name);
    auto a = experiments::make_algorithm(name, config, torch::kCPU);
    EXPECT_EQ(a->name(), name);
    agents::IterationStats s;
    while (a->env_steps() < 400) s = a->iterate();
    EXPECT_EQ(s.iteration, 4);
    ASSERT_EQ(s.values.size(), a->stat_columns().size());
    // Every algorithm learns by the fourth iteration: its critic, its value network or (PETS) its model.
    const char* learnt = name == "pets" ? "model_loss" : (name == "ppo" || name == "cpo") ? "value_loss" : "q_loss";
    EXPECT_TRUE(std::isfinite(s.value(learnt)));
    const auto ev = a->evaluate(1, 5);
    a->after_evaluation(ev);
    const auto path = (dir.path() / (name + ".pt")).string();
    agents::save_checkpoint(*a, path);

    auto b = experiments::make_algorithm(name, config, torch::kCPU);
    agents::load_checkpoint(*b, path);
    EXPECT_EQ(b->env_steps(), a->env_steps());
    EXPECT_EQ(b->iteration(), a->iteration());
    EXPECT_EQ(b->fingerprint(), a->fingerprint());
    // The restored policy acts as the saved one.
    EXPECT_EQ(b->evaluate(1, 9).mean, a->evaluate(1, 9).mean);
    // And training goes on from the restored counters.
    EXPECT_EQ(b->iterate().iteration, 5);
  }
}

namespace {

// One iteration of `a` while a stop is requested (as SIGTERM would).
agents::IterationStats iterate_asked_to_stop(agents::Algorithm& a) {
  StopSignals signals;
  StopSignals::request(SIGTERM);
  return a.iterate();
}

// The iteration's statistics but the wall-clock ones, printed (NaN equals NaN).
std::string stats_without_timings(const agents::IterationStats& s) {
  std::string out = fmt::format("{} {} {}", s.iteration, s.env_steps, s.train_return);
  for (const auto& [name, value] : s.values) {
    if (!cdm::test::is_timing_column(name)) out += fmt::format(" {}={}", name, value);
  }
  return out;
}

}  // namespace

TEST(Registry, AnIterationStoppedPartWayIsFinishedAsIfUninterrupted) {
  cdm::test::TempDir dir;
  for (const std::string name : {"cdm", "sac", "mbpo", "pets", "td3", "ppo", "cpo", "learned_ccm"}) {
    SCOPED_TRACE(name);
    // Iterations of 100 env steps; the fourth starts with the first model fit (warm-up 300) and
    // updates after every step.
    const auto config = short_config(name);
    auto whole = experiments::make_algorithm(name, config, torch::kCPU);
    for (int i = 0; i < 3; ++i) whole->iterate();
    const auto expected = stats_without_timings(whole->iterate());
    const double expected_eval = whole->evaluate(1, 9).mean;

    auto a = experiments::make_algorithm(name, config, torch::kCPU);
    for (int i = 0; i < 3; ++i) a->iterate();
    auto s = iterate_asked_to_stop(*a);
    if (name == "ppo" || name == "cpo") {  // on-policy: the iteration is finished
      EXPECT_TRUE(s.complete);
      EXPECT_EQ(a->iteration(), 4);
      continue;
    }
    // Stopped after one env step (and its update), then after one more.
    EXPECT_FALSE(s.complete);
    EXPECT_EQ(s.iteration, 4);
    EXPECT_EQ(a->env_steps(), 301);
    EXPECT_EQ(a->iteration(), 3);
    s = iterate_asked_to_stop(*a);
    EXPECT_FALSE(s.complete);
    EXPECT_EQ(a->env_steps(), 302);
    const auto path = (dir.path() / (name + ".pt")).string();
    agents::save_checkpoint(*a, path);

    // Continued in this process, and from the checkpoint (which restores LibTorch's generator
    // too): the iteration ends as the uninterrupted one did.
    const auto continued = a->iterate();
    EXPECT_TRUE(continued.complete);
    EXPECT_EQ(stats_without_timings(continued), expected);
    auto b = experiments::make_algorithm(name, config, torch::kCPU);
    agents::load_checkpoint(*b, path);
    EXPECT_EQ(b->env_steps(), 302);
    EXPECT_EQ(b->iteration(), 3);
    const auto resumed = b->iterate();
    EXPECT_TRUE(resumed.complete);
    EXPECT_EQ(stats_without_timings(resumed), expected);
    EXPECT_EQ(b->evaluate(1, 9).mean, expected_eval);
  }
}

TEST(Registry, ACheckpointOfOneAlgorithmIsRefusedByAnother) {
  cdm::test::TempDir dir;
  const auto path = (dir.path() / "sac.pt").string();
  auto sac = experiments::make_algorithm("sac", short_config("sac"), torch::kCPU);
  sac->iterate();
  agents::save_checkpoint(*sac, path);
  auto cdm_agent = experiments::make_algorithm("cdm", short_config("cdm"), torch::kCPU);
  const auto msg = error_of([&] { agents::load_checkpoint(*cdm_agent, path); });
  EXPECT_THAT(msg, HasSubstr("does not match"));
  EXPECT_THAT(msg, HasSubstr("algo=sac"));
  EXPECT_THAT(msg, HasSubstr("algo=cdm"));
  EXPECT_EQ(cdm_agent->env_steps(), 0);  // nothing changed
}

TEST(Registry, SettingsBelongToTheirAlgorithm) {
  auto sac = experiments::make_run_config("sac");
  // SAC has no model: its config has no such key.
  EXPECT_THAT(error_of([&] { config::apply_override(sac, "model.members=3"); }),
              HasSubstr("unknown config key 'model'"));
  EXPECT_THAT(error_of([&] { sac.settings<agents::CdmSettings>(); }), HasSubstr("another algorithm"));
  // A config whose `algo` names another algorithm than its settings is refused.
  sac.algo = "cdm";
  EXPECT_THAT(error_of([&] { config::validate_all(sac); }), HasSubstr("settings of 'sac'"));
  EXPECT_THAT(error_of([&] { experiments::make_algorithm("cdm", experiments::make_run_config("sac"), torch::kCPU); }),
              HasSubstr("of algorithm 'sac'"));
}

TEST(Registry, AlgorithmsCanBeRegisteredFromOutside) {
  auto e = experiments::find_algorithm("sac");
  e.name = "sac_copy";
  experiments::register_algorithm(e);
  EXPECT_THROW(experiments::register_algorithm(e), ConfigError);  // taken
  EXPECT_THROW(experiments::register_algorithm(experiments::find_algorithm("sac")), ConfigError);
  const auto c = experiments::make_run_config("sac_copy");
  EXPECT_EQ(c.algo, "sac_copy");
  EXPECT_NO_THROW(experiments::make_algorithm("sac_copy", c, torch::kCPU));
  EXPECT_TRUE(experiments::unregister_algorithm("sac_copy"));
  EXPECT_FALSE(experiments::unregister_algorithm("sac"));  // built in
  EXPECT_THROW(experiments::make_run_config("sac_copy"), ConfigError);
}
