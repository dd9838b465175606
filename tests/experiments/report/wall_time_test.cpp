// The report's wall-time table on run directories written by the test: interpolation between
// metrics rows, extrapolation of a shorter run at its last 1,000 steps' rate, and the reference's
// wall time over each other method's, per environment and as a geometric mean.

#include "experiments/report/wall_time.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "experiments/report/format.h"
#include "experiments/report/report.h"
#include "experiments/report/statistics.h"
#include "tests/support/read_file.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"
#include "tests/support/written_run.h"

namespace fs = std::filesystem;
using namespace cdm::experiments::report;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

// A run of `algo` on `env` whose metrics rows are (steps[i], wall[i]).
void write_timed_run(const fs::path& dir, const std::string& algo, const std::string& env,
                     const std::vector<int>& steps, const std::vector<double>& wall) {
  cdm::test::write_run(dir, algo, env, 0, std::vector<double>(steps.size(), -100.0));
  std::ofstream m(dir / "metrics.csv");
  m << "iteration,env_steps,wall_s,eval_return,eval_return_std\n";
  for (size_t i = 0; i < steps.size(); ++i) m << i + 1 << ',' << steps[i] << ',' << wall[i] << ",-100,1\n";
}

}  // namespace

TEST(WallTime, ReadsBetweenRowsAndExtrapolatesAtTheLastThousandStepsRate) {
  cdm::test::TempDir tmp;
  // 1 s per 1,000 steps up to 5,000, then 2 s for the last 1,000 (the cost grew with the data).
  write_timed_run(tmp.path() / "r", "mbpo", "pendulum", {1000, 2000, 3000, 4000, 5000, 6000}, {1, 2, 3, 4, 5, 7});
  const auto run = read_run((tmp.path() / "r").string());
  const auto mid = project_wall_time(run, 2500);
  EXPECT_DOUBLE_EQ(mid.wall_s, 2.5);
  EXPECT_FALSE(mid.extrapolated);
  EXPECT_DOUBLE_EQ(mid.rate_s, 0.002);
  EXPECT_DOUBLE_EQ(project_wall_time(run, 6000).wall_s, 7.0);
  EXPECT_DOUBLE_EQ(project_wall_time(run, 500).wall_s, 0.5);
  const auto far = project_wall_time(run, 10000);
  EXPECT_TRUE(far.extrapolated);
  EXPECT_DOUBLE_EQ(far.wall_s, 7.0 + 0.002 * 4000);
}

TEST(WallTime, AShortRunTakesItsRateOverAllItsRowsAndOneRowHasNoRate) {
  cdm::test::TempDir tmp;
  write_timed_run(tmp.path() / "short", "sac", "pendulum", {250, 500, 750}, {1, 2, 4});
  const auto p = project_wall_time(read_run((tmp.path() / "short").string()), 1750);
  EXPECT_DOUBLE_EQ(p.rate_s, 3.0 / 500);
  EXPECT_DOUBLE_EQ(p.wall_s, 4.0 + 1000 * 3.0 / 500);
  write_timed_run(tmp.path() / "one", "sac", "pendulum", {250}, {1});
  const auto q = project_wall_time(read_run((tmp.path() / "one").string()), 1000);
  EXPECT_TRUE(q.extrapolated);
  EXPECT_TRUE(std::isnan(q.wall_s));
}

TEST(WallTime, TheTableGivesTheReferenceOverEachMethodPerEnvironmentAndTheirGeometricMean) {
  cdm::test::TempDir tmp;
  const auto runs = tmp.path() / "runs";
  // Environments in alphabetical order (cartpole_continuous, pendulum). cdm reaches 4,000 steps; mbpo stops at 2,000 (extrapolated); sac only runs on one environment.
  write_timed_run(runs / "p-cdm", "cdm", "pendulum", {1000, 2000, 3000, 4000}, {10, 20, 30, 40});
  write_timed_run(runs / "p-mbpo", "mbpo", "pendulum", {1000, 2000}, {100, 200});
  write_timed_run(runs / "c-cdm", "cdm", "cartpole_continuous", {1000, 2000, 3000, 4000}, {30, 60, 90, 120});
  write_timed_run(runs / "c-mbpo", "mbpo", "cartpole_continuous", {1000, 2000}, {50, 100});
  write_timed_run(runs / "c-sac", "sac", "cartpole_continuous", {2000, 4000}, {20, 40});
  auto o = cdm::test::quick_report_options(runs, tmp.path() / "report");
  o.wall_time_steps = 4000;
  const auto md = write_report(o).markdown;
  EXPECT_THAT(md, HasSubstr("## Wall time at 4000 env steps"));
  // mbpo on pendulum: 200 s + 0.1 s per step × 2,000 = 400 s; on cartpole 100 + 0.05 × 2,000 = 200 s.
  EXPECT_THAT(md, HasSubstr("| cdm | 2.0 min | 40 s |"));
  EXPECT_THAT(md, HasSubstr("| mbpo | 3.3 min * | 6.7 min * |"));
  EXPECT_THAT(md, HasSubstr("| sac | 40 s | — |"));
  EXPECT_THAT(md, HasSubstr("mbpo on pendulum: seed 0 stopped at 2000 env steps, 0.1 s per env step"));
  const std::vector<double> logs{std::log(120.0 / 200), std::log(40.0 / 400)};
  const auto s = summarize(logs);
  const double p = paired_t_p_value(logs, {0.0, 0.0});
  EXPECT_THAT(md, HasSubstr(fmt::format("| cdm ÷ mbpo | 0.6 * | 0.1 * | {:.3g} [{:.3g}, {:.3g}] (2 environments) |",
                                        std::exp(s.mean), std::exp(s.ci_low), std::exp(s.ci_high))));
  // Two comparisons, sac's untestable (one environment): Holm leaves mbpo's p as it is.
  EXPECT_THAT(md, HasSubstr(fmt::format("(2 environments) | {} ({}) |", fmt_p(p), fmt_p(p))));
  EXPECT_THAT(md, HasSubstr("| cdm ÷ sac | 3 | — | 3 (1 environment) | — |"));
  const auto csv = cdm::test::read_file(tmp.path() / "report" / "wall_time.csv");
  EXPECT_THAT(csv, HasSubstr(kWallTimeCsvHeader));
  EXPECT_THAT(csv, HasSubstr("pendulum,\"mbpo\",1,1,4000,400,0.1\n"));
  EXPECT_THAT(csv, HasSubstr("cartpole_continuous,\"cdm\",1,0,4000,120,0.03\n"));
}

TEST(WallTime, TheCommandLineAsksForTheTableAndRejectsABadStepCount) {
  cdm::test::TempDir tmp;
  const auto runs = tmp.path() / "runs";
  write_timed_run(runs / "p-cdm", "cdm", "pendulum", {1000, 2000}, {10, 20});
  write_timed_run(runs / "p-sac", "sac", "pendulum", {1000, 2000}, {5, 10});
  const auto out = tmp.path() / "report";
  const auto plain = cdm::test::run_cli({"report", "--runs", runs.string(), "--out", out.string(), "--no-plots",
                                         "--random-episodes", "2"});
  ASSERT_EQ(plain.code, 0) << plain.err;
  EXPECT_THAT(cdm::test::read_file(out / "report.md"), Not(HasSubstr("## Wall time")));
  EXPECT_FALSE(fs::exists(out / "wall_time.csv"));
  const auto with = cdm::test::run_cli({"report", "--runs", runs.string(), "--out", out.string(), "--no-plots",
                                        "--random-episodes", "2", "--wall-time-at", "3000"});
  ASSERT_EQ(with.code, 0) << with.err;
  EXPECT_THAT(cdm::test::read_file(out / "report.md"), HasSubstr("| cdm ÷ sac | 2 * | 2 (1 environment) | — |"));
  const auto bad = cdm::test::run_cli({"report", "--runs", runs.string(), "--out", out.string(), "--wall-time-at", "0"});
  EXPECT_NE(bad.code, 0);
  EXPECT_THAT(bad.err, HasSubstr("--wall-time-at"));
}
