// The `cdm` program's subcommands, run in-process.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace cdm::test {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

TEST(Cli, HelpAndVersion) {
  auto r = run_cli({"--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("rollout"));
  r = run_cli({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, StartsWith("cdm "));
  r = run_cli({"rollout", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("--init-state"));
  r = run_cli({});
  EXPECT_NE(r.code, 0);
}

TEST(Cli, EnvsListsDimensionsAndBounds) {
  const auto r = run_cli({"envs"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("pendulum"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("pendulum +3 +1 +2 +200  \\[-2, 2\\]"));
  EXPECT_THAT(r.out, ::testing::ContainsRegex("cartpole_continuous +4 +1 +4 +200  \\[-1, 1\\]"));
}

TEST(Cli, RolloutPrintsStatesAfterEachStep) {
  TempDir dir;
  const auto actions = dir.write("a.csv", "u\n1.0\n-2.0\n0.5\n");
  const auto r = run_cli({"rollout", "--env", "pendulum", "--actions", actions, "--init-state", "0.5,0.2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, StartsWith("t,reward,terminated,truncated,s0,s1\n0,-0.255,0,0,0.5354784576976577,"
                                "0.7095691539531523\n"));
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 4);
}

TEST(Cli, RolloutStopsAfterTermination) {
  TempDir dir;
  const auto actions = dir.write("a.csv", "1\n1\n1\n1\n");
  const auto r = run_cli({"rollout", "--env", "cartpole_continuous", "--actions", actions, "--init-state",
                          "2.39,1,0,0"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "t,reward,terminated,truncated,s0,s1,s2,s3\n"
                   "0,1,1,0,2.41,1.1951219512195121,0,-0.2926829268292683\n");  // 1 + 0.1951219512195122 rounds down
}

TEST(Cli, RolloutIsDeterministicAndHonoursResetNoise) {
  const auto a = run_cli({"rollout", "--env", "cartpole_continuous", "--random", "50", "--seed", "3"});
  const auto b = run_cli({"rollout", "--env", "cartpole_continuous", "--random", "50", "--seed", "3"});
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  TempDir dir;
  const auto actions = dir.write("a.csv", "0\n");
  const auto z = run_cli({"rollout", "--env", "pendulum", "--actions", actions, "--reset-noise", "0"});
  ASSERT_EQ(z.code, 0) << z.err;
  EXPECT_THAT(z.out, HasSubstr("\n0,-0,0,0,0,0\n"));
}

TEST(Cli, RolloutConfigOverrides) {
  const auto r = run_cli({"rollout", "--env", "pendulum", "--random", "10", "--set", "env.max_episode_steps=4"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("\n3,"));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("\n4,")));
  const auto bad = run_cli({"rollout", "--env", "pendulum", "--random", "3", "--set", "env.max_steps=4"});
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("unknown config key 'env.max_steps'"));
  EXPECT_THAT(bad.err, HasSubstr("valid keys of section 'env': name, max_episode_steps, reset_noise, version"));
  const auto range = run_cli({"rollout", "--env", "pendulum", "--random", "3", "--set", "env.reset_noise=-1"});
  EXPECT_EQ(range.code, 1);
  EXPECT_THAT(range.err, HasSubstr("config key 'env.reset_noise': value -1 is out of range [0, 100]"));
}

TEST(Cli, RolloutBadInputNamesTheProblem) {
  TempDir dir;
  const auto bad_row = dir.write("bad.csv", "1\n2\nx\n");
  auto r = run_cli({"rollout", "--env", "pendulum", "--actions", bad_row});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("line 3"));
  const auto wide = dir.write("wide.csv", "1,2\n");
  r = run_cli({"rollout", "--env", "pendulum", "--actions", wide});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("line 1: 2 columns, expected 1"));
  r = run_cli({"rollout", "--env", "pendulum", "--random", "2", "--init-state", "1,2,3"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("--init-state: 3 values given, pendulum needs 2"));
  r = run_cli({"rollout", "--env", "pendulum", "--random", "2", "--init-state", "1,zz"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("not a finite number"));
  r = run_cli({"rollout", "--env", "pendulum", "--actions", (dir.path() / "none.csv").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("cannot open"));
  r = run_cli({"rollout", "--env", "nosuch", "--random", "2"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("unknown environment 'nosuch'"));
  r = run_cli({"rollout", "--env", "pendulum"});
  EXPECT_NE(r.code, 0);
  EXPECT_THAT(r.err, HasSubstr("--actions"));
}

}  // namespace
}  // namespace cdm::test
