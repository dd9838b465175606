#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "cdm/core/error.h"
#include "experiments/sweep/grid.h"
#include "experiments/sweep/sweep.h"

using cdm::experiments::sweep::slurm_time_limit_s;
using ::testing::HasSubstr;

TEST(SlurmTimeLimit, EveryFormOfSbatchTimeIsReadInSeconds) {
  EXPECT_EQ(slurm_time_limit_s({"--time=1"}), 60);
  EXPECT_EQ(slurm_time_limit_s({"--time=90:30"}), 90 * 60 + 30);
  EXPECT_EQ(slurm_time_limit_s({"--time=4:00:00"}), 4 * 3600);
  EXPECT_EQ(slurm_time_limit_s({"-t", "2-12"}), (2 * 24 + 12) * 3600);
  EXPECT_EQ(slurm_time_limit_s({"--time", "1-2:30"}), (26 * 60 + 30) * 60);
  EXPECT_EQ(slurm_time_limit_s({"-t1-0:0:5"}), 24 * 3600 + 5);
  EXPECT_EQ(slurm_time_limit_s({"--time=UNLIMITED"}), -1);
  EXPECT_EQ(slurm_time_limit_s({"--partition=cpu", "--time=5", "--time=10"}), 600);  // the last wins
  EXPECT_EQ(slurm_time_limit_s({"--partition=cpu", "--tmp=10G"}), std::nullopt);
}

TEST(SlurmTimeLimit, AnUnreadableTimeIsNamed) {
  try {
    slurm_time_limit_s({"--time=ten"});
    FAIL() << "no error";
  } catch (const cdm::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'ten' is not a Slurm time limit"));
  }
}

TEST(SlurmSweep, AWarningNotBelowTheTimeLimitIsRefusedBeforeAnythingIsSubmitted) {
  const auto grid = cdm::experiments::sweep::parse_grid("base:\n  algo: sac\n  steps: 300\n", "g.yaml", "");
  cdm::experiments::sweep::SweepOptions o;
  o.out_dir = "unused";
  o.slurm_args = {"--time=1"};
  o.slurm_warning_s = 60;
  std::ostringstream err;
  try {
    cdm::experiments::sweep::run_slurm(grid, o, err);
    FAIL() << "no error";
  } catch (const cdm::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--slurm-warning 60 s is not below the tasks' time limit (60 s)"));
  }
}
