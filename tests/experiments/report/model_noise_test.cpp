// The report's model-noise table on run directories written by the test: the fraction kept per
// seed against the same settings without noise, and against the reference's at the same noise.

#include "experiments/report/model_noise.h"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/config.h"
#include "experiments/report/format.h"
#include "experiments/report/report.h"
#include "experiments/report/statistics.h"
#include "experiments/run.h"
#include "tests/support/read_file.h"
#include "tests/support/temp_dir.h"
#include "tests/support/written_run.h"

namespace fs = std::filesystem;
using namespace cdm::experiments;
using namespace cdm::experiments::report;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

void write_noisy_run(const fs::path& dir, const std::string& algo, uint64_t seed, double final_return, double noise) {
  cdm::test::write_run(dir, algo, "pendulum", seed, {-1200, final_return});
  if (noise > 0) {
    auto c = load_run_config(dir.string());
    cdm::config::apply_override(c, fmt::format("model.noise={}", noise));
    std::ofstream(dir / "config.yaml") << cdm::config::to_yaml(c);
  }
}

ReportOptions options(const fs::path& tmp) { return cdm::test::quick_report_options(tmp / "runs", tmp / "report"); }

}  // namespace

TEST(ModelNoise, TheFractionKeptIsComparedSeedBySeed) {
  cdm::test::TempDir tmp;
  const std::vector<double> cdm_clean{-150, -160, -170}, cdm_noisy{-200, -300, -250};
  const std::vector<double> mbpo_clean{-140, -150, -180}, mbpo_noisy{-400, -500, -450};
  for (uint64_t s = 0; s < 3; ++s) {
    write_noisy_run(tmp.path() / "runs" / fmt::format("cdm-s{}", s), "cdm", s, cdm_clean[s], 0);
    write_noisy_run(tmp.path() / "runs" / fmt::format("cdm-n-s{}", s), "cdm", s, cdm_noisy[s], 0.1);
    write_noisy_run(tmp.path() / "runs" / fmt::format("mbpo-s{}", s), "mbpo", s, mbpo_clean[s], 0);
    write_noisy_run(tmp.path() / "runs" / fmt::format("mbpo-n-s{}", s), "mbpo", s, mbpo_noisy[s], 0.1);
  }
  const auto rep = write_report(options(tmp.path()));
  const double random = rep.envs.at(0).random;
  std::vector<double> kept_cdm, kept_mbpo, d;
  for (size_t i = 0; i < 3; ++i) {
    kept_cdm.push_back((cdm_noisy[i] - random) / (cdm_clean[i] - random));
    kept_mbpo.push_back((mbpo_noisy[i] - random) / (mbpo_clean[i] - random));
    d.push_back(kept_mbpo[i] - kept_cdm[i]);
  }
  const auto k = summarize(kept_mbpo), s = summarize(d);
  const double p = paired_t_p_value(kept_mbpo, kept_cdm);
  const auto& md = rep.markdown;
  EXPECT_THAT(md, HasSubstr("### Model noise on pendulum"));
  EXPECT_THAT(md, HasSubstr(fmt::format("| cdm | 0.1 | 3 | -160.0 | -250.0 | {:.1f} % [", 100 * summarize(kept_cdm).mean)));
  // One comparison in the table: its Holm value is its p.
  EXPECT_THAT(md, HasSubstr(fmt::format(
                      "| mbpo | 0.1 | 3 | -156.7 | -450.0 | {:.1f} % [{:.1f} %, {:.1f} %] | {:+.1f} [{:+.1f}, {:+.1f}] (3 "
                      "seeds) | {} ({}) |",
                      100 * k.mean, 100 * k.ci_low, 100 * k.ci_high, 100 * s.mean, 100 * s.ci_low, 100 * s.ci_high,
                      fmt_p(p), fmt_p(p))));
  const auto csv = cdm::test::read_file(tmp.path() / "report" / "model_noise.csv");
  EXPECT_THAT(csv, HasSubstr(kModelNoiseCsvHeader));
  EXPECT_THAT(csv, HasSubstr("pendulum,\"mbpo\",0.1,3,"));
}

TEST(ModelNoise, GroupsWithoutACleanTwinHaveNoTable) {
  cdm::test::TempDir tmp;
  for (uint64_t s = 0; s < 2; ++s) {
    write_noisy_run(tmp.path() / "runs" / fmt::format("cdm-n-s{}", s), "cdm", s, -200, 0.1);
    write_noisy_run(tmp.path() / "runs" / fmt::format("sac-s{}", s), "sac", s, -150, 0);
  }
  const auto rep = write_report(options(tmp.path()));
  EXPECT_THAT(rep.markdown, Not(HasSubstr("Model noise on")));
  EXPECT_FALSE(fs::exists(tmp.path() / "report" / "model_noise.csv"));
}
