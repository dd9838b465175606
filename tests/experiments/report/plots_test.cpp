// gnuplot figures: a panel whose series have no finite point (a run's losses during its warm-up)
// is drawn, not an error; a log axis keeps every band on it.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <regex>
#include <sstream>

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

TEST(Plots, ALogAxisDrawsABandReachingBelowZeroAtItsFloor) {
  cdm::test::TempDir tmp;
  // Two series three orders of magnitude apart; the first one's t-band reaches below zero.
  Panel p{"energy ratio", "env steps", "ratio",
          {{"closed loop", {1, 2, 3}, {1.5, 1.2, 1.1}, {-3.0, 0.4, 0.9}, {6.0, 2.0, 1.3}},
           {"open loop", {1, 2, 3}, {120, 200, 250}, {-40, 80, 100}, {280, 320, 400}}},
          true, {{"alpha^2", 0.9025}}};
  Figure f;
  f.path = (tmp.path() / "log.png").string();
  ASSERT_NO_THROW(draw_lines(f, {p}, 1));
  EXPECT_GT(fs::file_size(f.path), 1000u);
  const auto script = cdm::test::read_file(tmp.path() / "log.gp");
  EXPECT_NE(script.find("set logscale y"), std::string::npos) << script;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(script, m, std::regex(R"(set yrange \[([^:]+):([^\]]+)\])"))) << script;
  const double floor = std::stod(m[1]), ceiling = std::stod(m[2]);
  EXPECT_GT(floor, 0.0);
  EXPECT_LT(floor, 0.9025);  // the guide is on the axis
  EXPECT_GT(ceiling, 250.0);
  // Every band end in the data is on the axis: the non-positive ones at its floor.
  std::istringstream data(cdm::test::read_file(tmp.path() / "log.dat"));
  int rows = 0;
  for (std::string line; std::getline(data, line);) {
    std::istringstream in(line);
    double x, y, low, high;
    if (!(in >> x >> y >> low >> high)) continue;
    ++rows;
    EXPECT_GE(low, floor * (1 - 1e-6)) << line;
    EXPECT_LE(low, y) << line;
  }
  EXPECT_EQ(rows, 6);
}

TEST(Plots, ALogAxisSpanningLessThanADecadeHasLabelsAndTheNextPanelItsOwn) {
  cdm::test::TempDir tmp;
  Panel log_panel{"energy ratio", "env steps", "ratio", {{"cdm", {1, 2, 3}, {0.9, 0.6, 0.3}, {}, {}}}, true, {}};
  Panel linear{"return", "env steps", "return", {{"cdm", {1, 2, 3}, {10, 20, 30}, {}, {}}}, false, {}};
  Figure f;
  f.path = (tmp.path() / "tics.png").string();
  ASSERT_NO_THROW(draw_lines(f, {log_panel, linear}, 2));
  const auto script = cdm::test::read_file(tmp.path() / "tics.gp");
  // 0.3 to 0.9 (the axis a little wider) holds one decade mark; the labels are 1, 2, 3 and 5 of each
  // decade on the axis.
  EXPECT_NE(script.find("set ytics (0.3, 0.5, 1)"), std::string::npos) << script;
  const auto linear_at = script.find("set title 'return'");
  ASSERT_NE(linear_at, std::string::npos);
  EXPECT_NE(script.find("set ytics autofreq", linear_at), std::string::npos) << script;
}

TEST(Plots, ALogAxisOfManyDecadesKeepsOneLabelPerDecade) {
  cdm::test::TempDir tmp;
  Panel p{"energy ratio", "env steps", "ratio", {{"cdm", {1, 2, 3}, {0.01, 1, 1e6}, {}, {}}}, true, {}};
  Figure f;
  f.path = (tmp.path() / "wide.png").string();
  ASSERT_NO_THROW(draw_lines(f, {p}, 1));
  const auto script = cdm::test::read_file(tmp.path() / "wide.gp");
  EXPECT_EQ(script.find("set ytics ("), std::string::npos) << script;
  EXPECT_NE(script.find("set ytics autofreq"), std::string::npos) << script;
}

TEST(Plots, AScriptRedrawsItsFigureAfterTheFolderMoves) {
  cdm::test::TempDir tmp;
  fs::create_directories(tmp.path() / "report");
  Panel lines{"return", "env steps", "return", {{"cdm", {1, 2, 3}, {1, 2, 3}, {0, 1, 2}, {2, 3, 4}}}, false,
              {{"random policy", 0.5}}};
  Figure f;
  f.path = (tmp.path() / "report" / "curves.png").string();
  ASSERT_NO_THROW(draw_lines(f, {lines, lines}, 2));
  Figure g;
  g.path = (tmp.path() / "report" / "finals.png").string();
  ASSERT_NO_THROW(draw_estimates(g, {"final"}, "return", {{{"cdm", 1.0, 0.5, 1.5}}}, 1));
  for (const char* name : {"curves.gp", "finals.gp"}) {
    const auto script = cdm::test::read_file(tmp.path() / "report" / name);
    EXPECT_EQ(script.find(tmp.path().string()), std::string::npos) << name << ":\n" << script;
  }
  // The folder elsewhere: each script, run inside it, draws its figure again.
  fs::rename(tmp.path() / "report", tmp.path() / "moved");
  for (const char* name : {"curves", "finals"}) {
    const auto png = tmp.path() / "moved" / (std::string(name) + ".png");
    fs::remove(png);
    const std::string cmd = "cd '" + (tmp.path() / "moved").string() + "' && gnuplot " + name + ".gp 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    EXPECT_TRUE(fs::exists(png)) << png;
  }
}
