#include "experiments/evaluation_record.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "tests/support/read_file.h"
#include "tests/support/temp_dir.h"

using namespace cdm::experiments;
using ::testing::HasSubstr;

namespace {

EvaluationRecord record(double obs_noise, int episodes, double mean) {
  EvaluationRecord r;
  r.obs_noise = obs_noise;
  r.episodes = episodes;
  r.seed = 17;
  r.env_steps = 1000;
  r.mean = mean;
  r.std = 1.5;
  r.returns.assign(static_cast<size_t>(episodes), mean);
  return r;
}

}  // namespace

TEST(EvaluationRecord, NamesItsCondition) {
  auto r = record(0.1, 30, 0);
  EXPECT_EQ(r.condition(), "obs noise 0.1, 30 episodes");
  r.obs_noise = 0;
  EXPECT_EQ(r.condition(), "no noise, 30 episodes");
  r.model_noise = 0.2;
  r.run_seed = false;
  r.sets = {"env.cost=true"};
  EXPECT_EQ(r.condition(), "model noise 0.2, 30 episodes, seed 17, env.cost=true");
}

TEST(EvaluationRecord, ARecordReplacesTheEntryOfItsConditionOnly) {
  cdm::test::TempDir tmp;
  const auto dir = tmp.path().string();
  EXPECT_TRUE(read_evaluations(dir).empty());
  record_evaluation(dir, record(0, 30, -5));
  record_evaluation(dir, record(0.1, 30, -6));
  record_evaluation(dir, record(0.1, 10, -7));
  record_evaluation(dir, record(0.1, 30, -8));
  const auto r = read_evaluations(dir);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].mean, -5);
  EXPECT_EQ(r[1].mean, -8);
  EXPECT_EQ(r[1].returns, std::vector<double>(30, -8));
  EXPECT_EQ(r[2].episodes, 10);
  EXPECT_TRUE(r[1].same_condition(record(0.1, 30, 0)));
  // Another seed than the run's own is another condition; two runs' own seeds are the same one.
  auto other = record(0.1, 30, 0);
  other.run_seed = false;
  EXPECT_FALSE(r[1].same_condition(other));
}

TEST(EvaluationRecord, AMalformedFileIsNamedAndLeftAsItWas) {
  cdm::test::TempDir tmp;
  const auto path = tmp.path() / kEvaluationsFile;
  for (const std::string text : {"{not json", R"({"evaluations": [{"obs_noise": 0.1}]})",
                                 R"({"evaluations": [{"obs_noise": -1, "model_noise": 0, "episodes": 3, "run_seed": true,
                                     "seed": 1, "sets": [], "env_steps": 5, "mean": 0, "std": 0, "cost": 0,
                                     "returns": [0, 0, 0]}]})"}) {
    std::ofstream(path) << text;
    try {
      read_evaluations(tmp.path().string());
      ADD_FAILURE() << "no error for " << text;
    } catch (const cdm::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path.string()));
    }
    EXPECT_THROW(record_evaluation(tmp.path().string(), record(0, 3, 0)), cdm::InputError);
    EXPECT_EQ(cdm::test::read_file(path), text);
  }
}
