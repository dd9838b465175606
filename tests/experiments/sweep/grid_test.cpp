#include "experiments/sweep/grid.h"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "tests/support/error_of.h"

using cdm::experiments::sweep::parse_grid;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

namespace {

std::vector<std::string> names(const cdm::experiments::sweep::Grid& g) {
  std::vector<std::string> n;
  for (const auto& r : g.runs) n.push_back(r.name);
  return n;
}

std::string value_of(cdm::agents::RunConfig c, const std::string& key) {
  for (const auto& kv : cdm::config::values(c)) {
    if (kv.first == key) return kv.second;
  }
  return "";
}

}  // namespace

TEST(Grid, RunsAreTheProductOfTheAxesAndTheVariantsNamedFromTheirSettings) {
  const auto g = parse_grid(R"(
description: two methods, two environments, two seeds
base: {steps: 700, eval.episodes: 2}
axes:
  env.name: [pendulum, cartpole_continuous]
  seed: [0, 1]
variants:
  cdm: {algo: cdm}
  cdm_no_contraction: {algo: cdm, stability.beta_stab_init: 0}
)",
                            "g.yaml");
  EXPECT_EQ(g.description, "two methods, two environments, two seeds");
  EXPECT_THAT(names(g), ElementsAre("pendulum-cdm-s0", "pendulum-cdm_no_contraction-s0", "pendulum-cdm-s1",
                                    "pendulum-cdm_no_contraction-s1", "cartpole_continuous-cdm-s0",
                                    "cartpole_continuous-cdm_no_contraction-s0", "cartpole_continuous-cdm-s1",
                                    "cartpole_continuous-cdm_no_contraction-s1"));
  const auto& r = g.runs[3];
  EXPECT_EQ(r.variant, "cdm_no_contraction");
  EXPECT_EQ(r.config.algo, "cdm");
  EXPECT_EQ(r.config.env.name, "pendulum");
  EXPECT_EQ(r.config.seed, 1);
  EXPECT_EQ(r.config.steps, 700);
  EXPECT_EQ(r.config.eval.episodes, 2);
  EXPECT_EQ(r.setting("stability.beta_stab_init"), "0");
  // The preset is applied under the settings: the efficient CartPole file sets 5 updates per step.
  EXPECT_EQ(value_of(g.runs[4].config, "schedule.updates_per_step"), "5");
  EXPECT_THAT(r.train_args("out/x"),
              ElementsAre("train", "--algo", "cdm", "--env", "pendulum", "--seed", "1", "--steps", "700", "--set",
                          "eval.episodes=2", "--set", "stability.beta_stab_init=0", "--out", "out/x", "--resume"));
}

TEST(Grid, OtherAxesNameTheRunAndRulesAndScalesApply) {
  const auto text = R"(
base: {algo: sac, steps: 2000}
axes:
  sac.lr: [0.001, 0.0003]
  seed: [4]
when:
  - match: {sac.lr: 0.001}
    set: {steps: 1000}
scales:
  cpu:
    base: {steps: 500, preset: paper}
    axes: {seed: [7, 8]}
    when:
      - match: {seed: 8}
        set: {eval.episodes: 3}
)";
  const auto g = parse_grid(text, "g.yaml");
  EXPECT_THAT(names(g), ElementsAre("pendulum-sac-sac.lr=0.001-s4", "pendulum-sac-sac.lr=0.0003-s4"));
  EXPECT_EQ(g.runs[0].config.steps, 1000);
  EXPECT_EQ(g.runs[1].config.steps, 2000);
  const auto cpu = parse_grid(text, "g.yaml", "cpu");
  EXPECT_THAT(names(cpu), ElementsAre("pendulum-sac-sac.lr=0.001-s7", "pendulum-sac-sac.lr=0.001-s8",
                                      "pendulum-sac-sac.lr=0.0003-s7", "pendulum-sac-sac.lr=0.0003-s8"));
  EXPECT_EQ(cpu.runs[0].preset, "paper");
  EXPECT_EQ(cpu.runs[0].config.steps, 1000);  // the top-level rule still applies, after the scale's base
  EXPECT_EQ(cpu.runs[2].config.steps, 500);
  EXPECT_EQ(cpu.runs[1].config.eval.episodes, 3);
  EXPECT_EQ(cpu.runs[0].config.eval.episodes, 10);
  const auto args = cpu.runs[0].train_args("d");
  EXPECT_THAT(std::vector<std::string>(args.begin(), args.begin() + 7),
              ElementsAre("train", "--algo", "sac", "--env", "pendulum", "--preset", "paper"));
}

TEST(Grid, MistakesAreErrorsNamingThem) {
  const auto err = [](const std::string& text, const std::string& scale = "") {
    return cdm::test::error_of([&] { parse_grid(text, "g.yaml", scale); });
  };
  EXPECT_THAT(err("axes: {algo: [cdm, nosuch]}"), HasSubstr("nosuch"));
  EXPECT_THAT(err("axes: {algo: [cdm, nosuch]}"), HasSubstr("g.yaml: the run {algo=nosuch}"));
  EXPECT_THAT(err("base: {no.such_key: 1}"), HasSubstr("no.such_key"));
  EXPECT_THAT(err("base: {steps: 0}"), HasSubstr("steps"));
  EXPECT_THAT(err("axes: {seed: 3}"), HasSubstr("g.yaml:1: axis 'seed' must be a non-empty list"));
  EXPECT_THAT(err("axes: {seed: []}"), HasSubstr("non-empty list"));
  EXPECT_THAT(err("bases: {}"), HasSubstr("g.yaml:1: unknown key 'bases' in the grid"));
  EXPECT_THAT(err("base: {steps: [1, 2]}"), HasSubstr("base's value of 'steps' must be a single value"));
  EXPECT_THAT(err("variants: {a b: {algo: sac}}"), HasSubstr("variant name 'a b'"));
  EXPECT_THAT(err("when: [{match: {seed: 0}}]"), HasSubstr("needs `set`"));
  EXPECT_THAT(err("base: {algo: sac}", "cpu"), HasSubstr("no scale 'cpu' (scales: none)"));
  EXPECT_THAT(err("base: {algo: sac}\nscales: {gpu: {}}", "cpu"), HasSubstr("no scale 'cpu' (scales: gpu)"));
  EXPECT_THAT(err("axes: {seed: [1, 1]}"), HasSubstr("two runs are both named 'pendulum-cdm-s1'"));
  EXPECT_THAT(err("axes: [1"), HasSubstr("not valid YAML"));
  EXPECT_THAT(err("- 1"), HasSubstr("a grid file is a mapping"));
  EXPECT_THAT(cdm::test::error_of([] { cdm::experiments::sweep::load_grid("/nonexistent/grid.yaml"); }),
              HasSubstr("cannot read grid file '/nonexistent/grid.yaml'"));
}

TEST(Grid, EveryPaperGridExpandsAtEachOfItsScales) {
  const std::string dir = std::string(CDM_SOURCE_DIR) + "/experiments/paper/";
  // The grids that fit a two-core machine only at a `cpu` scale; the others run at the top level.
  const std::vector<std::string> with_cpu_scale{
      "cartpole_stability", "mujoco_budgets",     "table3_wall_time", "table4_final", "table5_sample_efficiency",
      "table6_ablations",   "table7_metric_architecture", "table8_learned_ccm", "sec76_model_noise", "sec77_basin",
      "sec710_sensitivity"};
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    const std::string f = e.path().stem().string();
    const bool cpu = std::find(with_cpu_scale.begin(), with_cpu_scale.end(), f) != with_cpu_scale.end();
    for (const std::string scale : {"", "cpu"}) {
      if (scale == "cpu" && !cpu) {
        EXPECT_THAT(cdm::test::error_of([&] { cdm::experiments::sweep::load_grid(e.path().string(), scale); }),
                    HasSubstr("no scale 'cpu'"))
            << f;
        continue;
      }
      const auto g = cdm::experiments::sweep::load_grid(e.path().string(), scale);
      EXPECT_FALSE(g.runs.empty()) << f << " " << scale;
      EXPECT_FALSE(g.description.empty()) << f;
    }
  }
  EXPECT_EQ(files, with_cpu_scale.size() + 1);  // and cdm_paper_protocol, at the paper scale only
  const auto protocol = cdm::experiments::sweep::load_grid(dir + "cdm_paper_protocol.yaml");
  EXPECT_EQ(protocol.runs.size(), 2u * 5u * 5u);
  const auto main = cdm::experiments::sweep::load_grid(dir + "table4_final.yaml", "cpu");
  EXPECT_EQ(main.runs.size(), 9u * 5u * 3u);
}
