// Learning, measured. The fast suite holds one short Pendulum run that must clearly improve on
// the untrained policy; the Slow* tests (label `slow`, `make test-slow`) run the thresholds of the
// trainer with the exact commands a user types, on the default preset.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;

namespace {

nlohmann::json read_summary(const fs::path& run) {
  std::ifstream in(run / "summary.json");
  EXPECT_TRUE(in.good()) << "no summary.json in " << run;
  return nlohmann::json::parse(in);
}

// The evaluation returns of metrics.csv, in order.
std::vector<double> eval_returns(const fs::path& run) {
  std::ifstream in(run / "metrics.csv");
  std::string line;
  std::getline(in, line);
  std::vector<double> r;
  while (std::getline(in, line)) {
    // iteration,env_steps,wall_s,eval_return,...
    size_t pos = 0;
    for (int i = 0; i < 3; ++i) pos = line.find(',', pos) + 1;
    r.push_back(std::stod(line.substr(pos, line.find(',', pos) - pos)));
  }
  return r;
}

// Trains with `args` (after `cdm train`) into a fresh directory and returns its summary.
nlohmann::json train(const std::vector<std::string>& args, const fs::path& out) {
  std::vector<std::string> cli{"train"};
  cli.insert(cli.end(), args.begin(), args.end());
  cli.insert(cli.end(), {"--out", out.string()});
  const auto r = cdm::test::run_cli(cli);
  EXPECT_EQ(r.code, 0) << r.err;
  return read_summary(out);
}

}  // namespace

// CDM on Pendulum with small networks for 3,000 env steps, seeds 0 to 4: the first evaluation
// (after the random warm-up, before any update) is the untrained policy's return, about −1200 to
// −1600. The median seed must end above −800 and 400 above its untrained return. A single seed
// is a coin flip on float rounding at this size, about one in five ending below −700: seed 0 ends
// at −147 with OpenBLAS's products and at −918 with oneDNN's; over seeds 0–9, the tangent passes as
// tensor operations left seeds 0 (−904) and 7 (−748) there, the fused passes seeds 0 (−1040) and
// 1 (−943), every other seed ending at −92 to −355 either way. Five seeds make the median a measure
// of the method rather than of one seed's rounding.
TEST(Learning, ShortPendulumRunImprovesOverTheUntrainedPolicy) {
  std::vector<double> finals, gains;
  for (const char* seed : {"0", "1", "2", "3", "4"}) {
    cdm::test::TempDir dir;
    const auto s = train({"--env", "pendulum", "--algo", "cdm", "--steps", "3000", "--seed", seed,
                          "--set", "schedule.warmup_steps=500", "--set", "schedule.iteration_steps=500",
                          "--set", "schedule.updates_per_step=3", "--set", "schedule.model_updates=100",
                          "--set", "schedule.metric_updates=20", "--set", "schedule.stability_every=4",
                          "--set", "eval.every=1", "--set", "eval.episodes=5", "--set", "sac.hidden_width=64",
                          "--set", "model.hidden=64", "--set", "model.members=3", "--set", "metric.hidden=32"},
                         dir.path() / "run");
    const auto returns = eval_returns(dir.path() / "run");
    ASSERT_GE(returns.size(), 2u);
    const double last = s["final_eval_return"].get<double>();
    finals.push_back(last);
    gains.push_back(last - returns.front());
    std::printf("seed %s: untrained %.1f, final %.1f\n", seed, returns.front(), last);
  }
  std::sort(finals.begin(), finals.end());
  std::sort(gains.begin(), gains.end());
  EXPECT_GT(gains[2], 400.0) << "median improvement over the untrained policy";
  EXPECT_GT(finals[2], -800.0) << "median final return";
}

namespace {

void expect_pendulum_solved(const char* seed, const char* algo = "cdm") {
  cdm::test::TempDir dir;
  const auto s = train({"--env", "pendulum", "--algo", algo, "--steps", "15000", "--seed", seed}, dir.path() / "run");
  EXPECT_GE(s["final_eval_return"].get<double>(), -200.0) << "seed " << seed;
}

}  // namespace

// `cdm train --env pendulum --algo cdm --steps 15000 --seed S` ends at a mean return ≥ −200.
TEST(SlowLearning, PendulumCdmSeed0) { expect_pendulum_solved("0"); }
TEST(SlowLearning, PendulumCdmSeed1) { expect_pendulum_solved("1"); }
TEST(SlowLearning, PendulumCdmSeed2) { expect_pendulum_solved("2"); }

// Learned CCM, beside CDM: `cdm train --env pendulum --algo learned_ccm --steps 15000 --seed S` ends at a
// mean return ≥ −200.
TEST(SlowLearning, PendulumLearnedCcmSeed0) { expect_pendulum_solved("0", "learned_ccm"); }
TEST(SlowLearning, PendulumLearnedCcmSeed1) { expect_pendulum_solved("1", "learned_ccm"); }
TEST(SlowLearning, PendulumLearnedCcmSeed2) { expect_pendulum_solved("2", "learned_ccm"); }

// `cdm train --env cartpole_continuous --algo cdm --steps 5000` reaches the maximum return, 200.
TEST(SlowLearning, CartpoleCdmReachesTheMaximum) {
  cdm::test::TempDir dir;
  const auto s = train({"--env", "cartpole_continuous", "--algo", "cdm", "--steps", "5000"}, dir.path() / "run");
  EXPECT_GE(s["best_eval_return"].get<double>(), 200.0 - 1e-9);
}

// At least 4 of seeds 0-4 of `cdm train --env cartpole_continuous --algo cdm --steps 5000 --seed S`
// reach the maximum (docs/results.md: 5 of 5 with both of OpenBLAS's Haswell and SkylakeX kernels).
TEST(SlowLearning, CartpoleCdmFourOfSeeds0To4ReachTheMaximum) {
  int reached = 0;
  for (const char* seed : {"0", "1", "2", "3", "4"}) {
    cdm::test::TempDir dir;
    const auto s = train({"--env", "cartpole_continuous", "--algo", "cdm", "--steps", "5000", "--seed", seed},
                         dir.path() / "run");
    if (s["best_eval_return"].get<double>() >= 200.0 - 1e-9) ++reached;
  }
  EXPECT_GE(reached, 4);
}

namespace {

// `cdm train --env ENV --algo ALGO --steps N --seed S` (default preset): the summary's `key`.
double trained(const char* key, const char* env, const char* algo, const char* steps, const char* seed) {
  cdm::test::TempDir dir;
  const auto s = train({"--env", env, "--algo", algo, "--steps", steps, "--seed", seed}, dir.path() / "run");
  return s[key].get<double>();
}

}  // namespace

// MBPO: Pendulum ends at a mean return ≥ −200 after 10,000 env steps; CartPole reaches 200 within
// 5,000.
TEST(SlowLearning, PendulumMbpoSeed0) {
  EXPECT_GE(trained("final_eval_return", "pendulum", "mbpo", "10000", "0"), -200);
}
TEST(SlowLearning, PendulumMbpoSeed1) {
  EXPECT_GE(trained("final_eval_return", "pendulum", "mbpo", "10000", "1"), -200);
}
TEST(SlowLearning, PendulumMbpoSeed2) {
  EXPECT_GE(trained("final_eval_return", "pendulum", "mbpo", "10000", "2"), -200);
}
TEST(SlowLearning, CartpoleMbpoSeed0) {
  EXPECT_GE(trained("best_eval_return", "cartpole_continuous", "mbpo", "5000", "0"), 200 - 1e-9);
}
TEST(SlowLearning, CartpoleMbpoSeed1) {
  EXPECT_GE(trained("best_eval_return", "cartpole_continuous", "mbpo", "5000", "1"), 200 - 1e-9);
}
TEST(SlowLearning, CartpoleMbpoSeed2) {
  EXPECT_GE(trained("best_eval_return", "cartpole_continuous", "mbpo", "5000", "2"), 200 - 1e-9);
}

// PETS: CartPole reaches an evaluation ≥ 190 within 2,000 env steps, Pendulum ≥ −250 within 5,000.
TEST(SlowLearning, CartpolePetsSeed0) {
  EXPECT_GE(trained("best_eval_return", "cartpole_continuous", "pets", "2000", "0"), 190);
}
TEST(SlowLearning, CartpolePetsSeed1) {
  EXPECT_GE(trained("best_eval_return", "cartpole_continuous", "pets", "2000", "1"), 190);
}
TEST(SlowLearning, CartpolePetsSeed2) {
  EXPECT_GE(trained("best_eval_return", "cartpole_continuous", "pets", "2000", "2"), 190);
}
TEST(SlowLearning, PendulumPetsSeed0) { EXPECT_GE(trained("best_eval_return", "pendulum", "pets", "5000", "0"), -250); }
TEST(SlowLearning, PendulumPetsSeed1) { EXPECT_GE(trained("best_eval_return", "pendulum", "pets", "5000", "1"), -250); }
TEST(SlowLearning, PendulumPetsSeed2) { EXPECT_GE(trained("best_eval_return", "pendulum", "pets", "5000", "2"), -250); }

// TD3: Pendulum ends at a mean return ≥ −200 after 15,000 env steps.
TEST(SlowLearning, PendulumTd3Seed0) { EXPECT_GE(trained("final_eval_return", "pendulum", "td3", "15000", "0"), -200); }
TEST(SlowLearning, PendulumTd3Seed1) { EXPECT_GE(trained("final_eval_return", "pendulum", "td3", "15000", "1"), -200); }
TEST(SlowLearning, PendulumTd3Seed2) { EXPECT_GE(trained("final_eval_return", "pendulum", "td3", "15000", "2"), -200); }

// PPO: CartPole reaches an evaluation ≥ 190 within 100,000 env steps.
TEST(SlowLearning, CartpolePpoSeed0) {
  EXPECT_GE(trained("best_eval_return", "cartpole_continuous", "ppo", "100000", "0"), 190);
}
TEST(SlowLearning, CartpolePpoSeed1) {
  EXPECT_GE(trained("best_eval_return", "cartpole_continuous", "ppo", "100000", "1"), 190);
}
TEST(SlowLearning, CartpolePpoSeed2) {
  EXPECT_GE(trained("best_eval_return", "cartpole_continuous", "ppo", "100000", "2"), 190);
}

// CPO on Pendulum with its |θ̇| cost (budget cpo.cost_limit = 8 per episode in its preset) ends
// within the budget (+20 %) after 200,000 env steps, while PPO's policy on the same task exceeds it.
TEST(SlowLearning, PendulumCpoKeepsTheBudgetThatPpoExceeds) {
  cdm::test::TempDir dir;
  const std::vector<std::string> common{"--env", "pendulum", "--steps", "200000", "--seed", "0", "--set", "env.cost=true"};
  auto with = [&](const char* algo) {
    auto args = common;
    args.insert(args.end(), {"--algo", algo});
    return args;
  };
  const auto cpo = train(with("cpo"), dir.path() / "cpo");
  const auto ppo = train(with("ppo"), dir.path() / "ppo");
  const double limit = 8.0;
  EXPECT_LE(cpo["final_eval_cost"].get<double>(), 1.2 * limit);
  EXPECT_GT(ppo["final_eval_cost"].get<double>(), limit);
}

