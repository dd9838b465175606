// gnuplot figures: a panel whose series have no finite point (a run's losses during its warm-up)
// is drawn, not an error.

#include <cmath>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "experiments/report/plots.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;
using namespace cdm::experiments::report;

TEST(Plots, APanelWithoutAFinitePointIsDrawnBesideOneWithData) {
  cdm::test::TempDir tmp;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Panel returns{"return", "env steps", "return", {{"eval", {250, 500}, {-1200, -900}, {}, {}}}, false, {}};
  Panel losses{"losses", "env steps", "loss", {{"dynamics_loss", {250, 500}, {nan, nan}, {}, {}},
                                              {"metric_loss", {250}, {nan}, {}, {}}}, false, {}};
  Panel empty_with_guide{"guided", "env steps", "ratio", {{"energy_ratio", {250}, {nan}, {}, {}}}, false,
                         {{"alpha^2", 0.9025}}};
  Figure f;
  f.path = (tmp.path() / "run.png").string();
  ASSERT_NO_THROW(draw_lines(f, {returns, losses, empty_with_guide}, 1));
  EXPECT_GT(fs::file_size(f.path), 1000u);
}
