// The report's table of certificates and recorded evaluations, on run directories written by the
// test: values of the final checkpoint only, paired by seed against the reference, Holm over the
// table's comparisons, ratios compared on a log scale.

#include "experiments/report/measurements.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "experiments/evaluation_record.h"
#include "experiments/report/report.h"
#include "experiments/report/statistics.h"
#include "tests/support/read_file.h"
#include "tests/support/temp_dir.h"
#include "tests/support/written_run.h"

namespace fs = std::filesystem;
using namespace cdm::experiments;
using namespace cdm::experiments::report;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

// A certificate of the checkpoint at `env_steps` with these headline values.
void write_certificate(const fs::path& dir, int64_t env_steps, double worst, double model_ratio) {
  std::ofstream(dir / "certificate.json") << fmt::format(
      R"({{"env_steps": {}, "options": {{"horizon": 50}},
 "one_step": {{"replay_buffer": {{"exact_worst_direction": {{"fraction": {}}}}}}},
 "decay": {{"model_mean_energy_ratio": [1.0, 0.5, {}], "true_env_mean_energy_ratio": [1.0, null],
            "true_env_fit": {{"lambda": 0.01}}}}}})",
      env_steps, worst, model_ratio);
}

void record(const fs::path& dir, double obs_noise, double mean, int64_t env_steps = 3000) {
  EvaluationRecord r;
  r.obs_noise = obs_noise;
  r.episodes = 30;
  r.env_steps = env_steps;
  r.mean = mean;
  r.returns.assign(30, mean);
  record_evaluation(dir.string(), r);
}

}  // namespace

TEST(Measurements, CertificatesAndEvaluationsAreComparedSeedBySeed) {
  cdm::test::TempDir tmp;
  const auto runs = tmp.path() / "runs";
  // Seeds 0-2 with and without the term; the runs end at 3,000 env steps.
  const std::vector<double> worst_cdm{0.7, 0.8, 0.75}, worst_off{0.4, 0.5, 0.6};
  const std::vector<double> model_cdm{2, 4, 8}, model_off{20, 80, 40};
  const std::vector<double> clean_cdm{190, 180, 200}, noisy_cdm{150, 170, 160};
  const std::vector<double> clean_off{195, 185, 200}, noisy_off{100, 120, 140};
  for (uint64_t s = 0; s < 3; ++s) {
    const auto a = runs / fmt::format("cdm-s{}", s), b = runs / fmt::format("off-s{}", s);
    cdm::test::write_run(a, "cdm", "cartpole_continuous", s, {100, 150, 200});
    cdm::test::write_run(b, "cdm", "cartpole_continuous", s, {100, 150, 200}, 0);
    write_certificate(a, 3000, worst_cdm[s], model_cdm[s]);
    write_certificate(b, 3000, worst_off[s], model_off[s]);
    record(a, 0, clean_cdm[s]);
    record(a, 0.1, noisy_cdm[s]);
    record(b, 0, clean_off[s]);
    record(b, 0.1, noisy_off[s]);
  }
  // SAC with one measurement: a family of its own.
  const std::vector<double> clean_sac{150, 170, 175};
  for (uint64_t s = 0; s < 3; ++s) {
    const auto c = runs / fmt::format("sac-s{}", s);
    cdm::test::write_run(c, "sac", "cartpole_continuous", s, {100, 150, 200});
    record(c, 0, clean_sac[s]);
  }
  // A fourth seed without the term whose measurements are of an earlier checkpoint: left out.
  const auto stale = runs / "off-s3";
  cdm::test::write_run(stale, "cdm", "cartpole_continuous", 3, {100, 150, 200}, 0);
  write_certificate(stale, 2000, 0.0, 1000);
  record(stale, 0, -50, 2000);

  const auto rep = write_report(cdm::test::quick_report_options(runs, tmp.path() / "report"));
  const auto& md = rep.markdown;
  EXPECT_THAT(md, HasSubstr("### Certificates and recorded evaluations on cartpole_continuous"));
  EXPECT_THAT(md, HasSubstr("2 measurements of another checkpoint than a run's last evaluation"));

  // Holm over the method's six comparisons: worst direction, model ratio, the fitted rate (equal:
  // p = 1), the two returns and the return change (the true-environment ratio is null: no row).
  std::vector<double> change_cdm, change_off;
  for (size_t i = 0; i < 3; ++i) {
    change_cdm.push_back(noisy_cdm[i] - clean_cdm[i]);
    change_off.push_back(noisy_off[i] - clean_off[i]);
  }
  std::vector<double> log_cdm, log_off;
  for (size_t i = 0; i < 3; ++i) {
    log_cdm.push_back(std::log(model_cdm[i]));
    log_off.push_back(std::log(model_off[i]));
  }
  const std::vector<double> p{paired_t_p_value(worst_off, worst_cdm), paired_t_p_value(log_off, log_cdm), 1.0,
                              paired_t_p_value(clean_off, clean_cdm), paired_t_p_value(noisy_off, noisy_cdm),
                              paired_t_p_value(change_off, change_cdm)};
  const auto holm = holm_adjust(p);
  const std::string off = "cdm stability.beta_stab_init=0";
  // The worst direction: fractions in %, the difference in points.
  std::vector<double> d;
  for (size_t i = 0; i < 3; ++i) d.push_back(100 * (worst_off[i] - worst_cdm[i]));
  auto s = summarize(d);
  EXPECT_THAT(md, HasSubstr(fmt::format("| one-step, buffer, exact worst direction | {} | 3 | 50.0 % [", off)));
  EXPECT_THAT(md, HasSubstr(fmt::format("| {:+.1f} [{:+.1f}, {:+.1f}] (3 seeds) | {:.3f} ({:.3f}) |", s.mean, s.ci_low,
                                        s.ci_high, p[0], holm[0])));
  // The model's energy growth: the geometric mean (4 and 40) and the factor between them.
  EXPECT_THAT(md, HasSubstr("| model E_50/E_0 | cdm | 3 | 4 ["));
  EXPECT_THAT(md, HasSubstr(fmt::format("| model E_50/E_0 | {} | 3 | 40.0 [", off)));
  EXPECT_THAT(md, HasSubstr(fmt::format("| ×10 [", off)));
  EXPECT_THAT(md, HasSubstr(fmt::format("(3 seeds) | {:.3f} ({:.3f}) |", p[1], holm[1])));
  // The change the noise makes, beside the returns.
  EXPECT_THAT(md, HasSubstr(fmt::format("| return change, obs noise 0.1, 30 episodes | {} | 3 | -73.3 [", off)));
  EXPECT_THAT(md, HasSubstr(fmt::format("(3 seeds) | {:.3f} ({:.3f}) |", p[5], holm[5])));
  const double p_sac = paired_t_p_value(clean_sac, clean_cdm);
  EXPECT_THAT(md, HasSubstr(fmt::format("(3 seeds) | {:.3f} ({:.3f}) |", p_sac, p_sac)));
  // A null ratio is not a measurement; the stale run's values are nowhere.
  EXPECT_THAT(md, Not(HasSubstr("true env E_50/E_0")));
  EXPECT_THAT(md, Not(HasSubstr("-50")));
  const auto csv = cdm::test::read_file(tmp.path() / "report" / "measurements.csv");
  EXPECT_THAT(csv, HasSubstr(kMeasurementsCsvHeader));
  EXPECT_THAT(csv, HasSubstr(fmt::format("cartpole_continuous,\"model E_50/E_0\",\"{}\",3,", off)));
}

TEST(Measurements, AReportWithoutThemHasNoTable) {
  cdm::test::TempDir tmp;
  cdm::test::write_run(tmp.path() / "a", "cdm", "pendulum", 0, {-900, -300});
  cdm::test::write_run(tmp.path() / "b", "cdm", "pendulum", 1, {-900, -400});
  const auto rep = write_report(cdm::test::quick_report_options(tmp.path(), tmp.path() / "report"));
  EXPECT_THAT(rep.markdown, Not(HasSubstr("Certificates and recorded evaluations")));
  EXPECT_FALSE(fs::exists(tmp.path() / "report" / "measurements.csv"));
}

TEST(Measurements, AMalformedCertificateIsAnErrorNamingIt) {
  for (const std::string text : {"[1, 2]", R"({"env_steps": "many"})",
                                 R"({"env_steps": 2000, "options": {"horizon": "x"}})", "{not json"}) {
    cdm::test::TempDir tmp;
    const auto dir = tmp.path() / "cdm-s0";
    cdm::test::write_run(dir, "cdm", "pendulum", 0, {-900, -300});
    std::ofstream(dir / "certificate.json") << text;
    try {
      build_report(cdm::test::quick_report_options(tmp.path()));
      ADD_FAILURE() << "no error for " << text;
    } catch (const cdm::InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr((dir / "certificate.json").string())) << text;
    }
  }
}
