#include "experiments/metrics_file.h"

#include <cmath>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"

using namespace cdm;
using ::testing::HasSubstr;

namespace {

const std::string kHeader = "iteration,env_steps,wall_s,eval_return,eval_return_std,train_return";

TEST(MetricsFile, KeepsTheRowsTheCheckpointCoversAndDropsACutOffLastLine) {
  // Iteration 3's row was cut off by a kill before its newline; iteration 2 is the checkpoint's.
  std::istringstream in(kHeader + "\n1,100,1.5,-900,10,\n\n2,200,3.25,-700,5,-800\n3,300,4.");
  const auto kept = experiments::keep_metrics_through(in, kHeader, 2, "metrics.csv");
  EXPECT_EQ(kept.text, kHeader + "\n1,100,1.5,-900,10,\n2,200,3.25,-700,5,-800\n");
  EXPECT_EQ(kept.wall_s, 3.25);
  EXPECT_EQ(kept.best_return, -700);
  std::istringstream later(kHeader + "\n1,100,1.5,-900,10,\n2,200,3.25,-700,5,-800\n");
  EXPECT_EQ(experiments::keep_metrics_through(later, kHeader, 1, "metrics.csv").text,
            kHeader + "\n1,100,1.5,-900,10,\n");
}

TEST(MetricsFile, ReadsEveryRowAsNumbersWithEmptyFieldsAsNaN) {
  std::istringstream in(kHeader + "\n1,100,1.5,-900,10,\n\n2,200,3.25,-700,5,-800\n3,300,4.");
  const auto m = experiments::read_metrics(in, "metrics.csv");
  ASSERT_EQ(m.columns.size(), 6u);
  ASSERT_EQ(m.rows.size(), 2u);  // the cut-off last line is left out
  EXPECT_EQ(m.column("eval_return"), (std::vector<double>{-900, -700}));
  EXPECT_TRUE(std::isnan(m.rows[0][5]));
  EXPECT_EQ(m.column_index("wall_s"), 2);
  EXPECT_EQ(m.column_index("nosuch"), -1);
  EXPECT_TRUE(m.column("nosuch").empty());
  std::istringstream short_row(kHeader + "\n1,100,1.5\n");
  try {
    experiments::read_metrics(short_row, "m.csv");
    ADD_FAILURE() << "a short row was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'m.csv' line 2: 3 fields where the header has 6"));
  }
  std::istringstream empty("");
  EXPECT_THROW(experiments::read_metrics(empty, "m.csv"), InputError);
}

TEST(MetricsFile, AMalformedRowOrAnotherHeaderIsAnErrorNamingTheLine) {
  std::istringstream bad(kHeader + "\n1,100,1.5,-900,10,\n2x,200,3,-1,0,\n");
  try {
    experiments::keep_metrics_through(bad, kHeader, 5, "m.csv");
    FAIL() << "a malformed iteration was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'m.csv' line 3: malformed row '2x,200,3,-1,0,'"));
  }
  std::istringstream wall(kHeader + "\n1,100,nan,-900,10,\n");
  EXPECT_THROW(experiments::keep_metrics_through(wall, kHeader, 5, "m.csv"), InputError);
  std::istringstream other("a,b\n1,2\n");
  EXPECT_THROW(experiments::keep_metrics_through(other, kHeader, 5, "m.csv"), InputError);
}

}  // namespace
