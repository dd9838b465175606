// gnuplot figures: a panel whose series have no finite point (a run's losses during its warm-up)
// is drawn, not an error.

#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <regex>

#include <gtest/gtest.h>

#include "experiments/report/plots.h"
#include "tests/support/read_file.h"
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

TEST(Plots, ABandTakesItsSeriesColour) {
  cdm::test::TempDir tmp;
  // The second series has a fixed colour other than its place in the panel.
  Panel p{"return", "env steps", "return",
          {{"a", {1, 2, 3}, {1, 2, 3}, {0, 1, 2}, {2, 3, 4}, 4}, {"b", {1, 2, 3}, {3, 2, 1}, {2, 1, 0}, {4, 3, 2}, 0}},
          false, {}};
  Figure f;
  f.path = (tmp.path() / "bands.png").string();
  ASSERT_NO_THROW(draw_lines(f, {p}, 1));
  const auto script = cdm::test::read_file(tmp.path() / "bands.gp");
  const std::regex band(R"(index (\d+) using 1:3:4 with filledcurves[^,]*lc rgb '([^']+)')");
  const std::regex line(R"(index (\d+) using 1:2 with [a-z ]+[0-9. ]*lw 2 lc rgb '([^']+)')");
  std::map<std::string, std::string> band_colour, line_colour;
  for (std::sregex_iterator it(script.begin(), script.end(), band), end; it != end; ++it)
    band_colour[(*it)[1]] = (*it)[2];
  for (std::sregex_iterator it(script.begin(), script.end(), line), end; it != end; ++it)
    line_colour[(*it)[1]] = (*it)[2];
  ASSERT_EQ(band_colour.size(), 2u) << script;
  EXPECT_EQ(band_colour, line_colour) << script;
  EXPECT_NE(line_colour["0"], line_colour["1"]);
}
