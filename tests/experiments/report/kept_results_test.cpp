// The reports kept under experiments/results/ are rebuilt from the runs kept beside them: what a
// fresh clone's `cdm report` gives is what the repository shows.

#include <filesystem>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "experiments/report/report.h"
#include "tests/support/read_file.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;
using namespace cdm::experiments::report;

namespace {

// `text` without the lines that embed figures and the blank line after each (a report made
// without plots has neither).
std::string without_figures(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  bool after_figure = false;
  while (std::getline(in, line)) {
    const bool figure = line.rfind("![", 0) == 0;
    if (!figure && !(after_figure && line.empty())) out += line + "\n";
    after_figure = figure;
  }
  return out;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
  return text;
}

}  // namespace

TEST(KeptResults, TheCartPoleStabilityReportIsRebuiltFromItsRuns) {
  const std::string source = CDM_SOURCE_DIR;
  const std::string grid = "experiments/results/cartpole_stability-cpu";
  cdm::test::TempDir tmp;
  ReportOptions o;  // the defaults `cdm report` made the kept report with
  o.runs = {source + "/" + grid};
  o.out_dir = (tmp.path() / "report").string();
  o.plots = false;
  const auto rep = write_report(o);
  const auto kept = fs::path(source) / grid / "report";
  EXPECT_EQ(without_figures(replaced(rep.markdown, source + "/", "")),
            without_figures(cdm::test::read_file(kept / "report.md")));
  for (const char* csv : {"groups.csv", "measurements.csv"}) {
    EXPECT_EQ(replaced(cdm::test::read_file(tmp.path() / "report" / csv), source + "/", ""),
              cdm::test::read_file(kept / csv))
        << csv;
  }
}
