// `cdm report` on run directories written by the test (no training): the paired comparison by seed
// with the Holm–Bonferroni correction over the report's comparisons, steps to the target compared
// seed by seed, holding CartPole's maximum, and the provenance of the runs.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/agents/cdm_agent.h"
#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "experiments/algorithms.h"
#include "experiments/report/report.h"
#include "experiments/run.h"
#include "experiments/report/statistics.h"
#include "tests/support/read_file.h"
#include "tests/support/temp_dir.h"
#include "tests/support/written_run.h"

namespace fs = std::filesystem;
using namespace cdm::experiments;
using namespace cdm::experiments::report;
using ::testing::HasSubstr;
using cdm::test::write_run;

namespace {

ReportOptions options(const fs::path& runs) { return cdm::test::quick_report_options(runs); }

const Group& group(const Report& r, const std::string& env, const std::string& label) {
  for (const auto& g : r.groups) {
    if (g.env == env && g.label == label) return g;
  }
  throw std::runtime_error("no group " + env + " " + label);
}

// The `plot` lines of a figure's gnuplot script.
std::vector<std::string> plot_lines(const fs::path& gp) {
  std::istringstream in(cdm::test::read_file(gp));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("plot ", 0) == 0) lines.push_back(line);
  }
  return lines;
}

size_t methods_in(const std::string& plot_line) {  // a method's line is 2 wide, a guide's 1.5
  size_t n = 0;
  for (size_t at = plot_line.find(" lw 2 "); at != std::string::npos; at = plot_line.find(" lw 2 ", at + 1)) ++n;
  return n;
}

// A one-seed run of CDM on Pendulum for each contraction rate: variants of the reference.
void write_alpha_variants(const fs::path& runs, const std::vector<const char*>& alphas) {
  for (const char* alpha : alphas) {
    const auto dir = runs / fmt::format("pendulum-alpha_{}-s0", alpha);
    write_run(dir, "cdm", "pendulum", 0, {-1400, -650, -171});
    auto c = load_run_config(dir.string());
    cdm::config::apply_override(c, fmt::format("contraction.alpha={}", alpha));
    std::ofstream(dir / "config.yaml") << cdm::config::to_yaml(c);
  }
}

}  // namespace

TEST(Report, MethodsArePairedBySeedAndCorrectedForTheReportsComparisons) {
  cdm::test::TempDir tmp;
  // Seeds 0–3; sac's runs are listed in another order than cdm's and pair by seed, not position.
  const std::vector<double> cdm_final{-150, -160, -140, -170}, sac_final{-152, -165, -141, -178};
  for (uint64_t s = 0; s < 4; ++s) {
    write_run(tmp.path() / fmt::format("cdm-s{}", s), "cdm", "pendulum", s, {-1200, -400, cdm_final[s]});
    write_run(tmp.path() / fmt::format("zz-sac-s{}", 3 - s), "sac", "pendulum", 3 - s, {-1200, -600, sac_final[3 - s]});
    write_run(tmp.path() / fmt::format("td3-s{}", s), "td3", "pendulum", s, {-1200, -900, cdm_final[s] - 30 - s});
  }
  const auto rep = build_report(options(tmp.path()));
  const auto& sac = group(rep, "pendulum", "sac");
  ASSERT_EQ(sac.pairs, 4u);
  std::vector<double> d;
  for (size_t i = 0; i < 4; ++i) d.push_back(sac_final[i] - cdm_final[i]);
  EXPECT_NEAR(sac.difference.mean, (-2 - 5 - 1 - 8) / 4.0, 1e-12);
  EXPECT_NEAR(sac.paired_p, paired_t_p_value(sac_final, cdm_final), 1e-12);
  EXPECT_NEAR(sac.p_value, welch_p_value(sac_final, cdm_final), 1e-12);
  EXPECT_NEAR(sac.detectable, detectable_difference(summarize(d).std, 4), 1e-9);
  // The paired test sees what Welch's cannot: the seeds' common spread cancels.
  EXPECT_LT(sac.paired_p, 0.1);
  EXPECT_GT(sac.p_value, 0.5);
  // Holm over the two comparisons (sac and td3 against cdm) of each test.
  const auto& td3 = group(rep, "pendulum", "td3");
  const auto holm = holm_adjust({sac.paired_p, td3.paired_p});
  EXPECT_NEAR(sac.paired_p_holm, holm[0], 1e-12);
  EXPECT_NEAR(td3.paired_p_holm, holm[1], 1e-12);
  EXPECT_TRUE(std::isnan(group(rep, "pendulum", "cdm").paired_p));
  // Every run reaches the target (90 % of the way to sac's final mean) at its third evaluation: the
  // seed-by-seed differences of steps to it are all 0.
  EXPECT_EQ(sac.steps_difference.n, 4u);
  EXPECT_EQ(sac.steps_difference.mean, 0.0);
}

TEST(Report, StepsToTheTargetAreComparedSeedBySeed) {
  cdm::test::TempDir tmp;
  // cdm reaches −200 at 2,000 env steps on every seed, sac at 3,000 (seeds 0, 1) or never (seed 2).
  for (uint64_t s = 0; s < 3; ++s) {
    write_run(tmp.path() / fmt::format("cdm-s{}", s), "cdm", "pendulum", s, {-1200, -150, -140, -140});
    write_run(tmp.path() / fmt::format("sac-s{}", s), "sac", "pendulum", s,
              s < 2 ? std::vector<double>{-1200, -700, -150, -150} : std::vector<double>{-1200, -700, -600, -500});
  }
  const auto rep = build_report(options(tmp.path()));
  const auto& sac = group(rep, "pendulum", "sac");
  ASSERT_EQ(sac.steps_difference.n, 2u);
  EXPECT_DOUBLE_EQ(sac.steps_difference.mean, -1000.0);  // cdm's 2,000 − sac's 3,000
  EXPECT_EQ(sac.reached, 2);
}

TEST(Report, HoldingCartPolesMaximumIsMeasuredAfterItIsFirstReached) {
  cdm::test::TempDir tmp;
  // Seed 0 reaches 200 at 2,000 steps, then 200, 190 (a drop of 10, below 195), 200: held 2 of 3.
  write_run(tmp.path() / "cdm-s0", "cdm", "cartpole_continuous", 0, {120, 200, 200, 190, 200});
  // Seed 1 reaches it at 1,000 and collapses to 63.8: held 1 of 4, deepest drop 136.2.
  write_run(tmp.path() / "cdm-s1", "cdm", "cartpole_continuous", 1, {200, 199, 63.8, 119, 119});
  // Seed 2 never reaches it.
  write_run(tmp.path() / "cdm-s2", "cdm", "cartpole_continuous", 2, {100, 150, 199.9, 199, 198});
  // Seed 3 reaches it at its last evaluation: nothing to hold yet, left out of the means.
  write_run(tmp.path() / "cdm-s3", "cdm", "cartpole_continuous", 3, {100, 150, 190, 195, 200});
  auto o = options(tmp.path());
  o.out_dir = (tmp.path() / "report").string();
  const auto rep = write_report(o);
  const auto& g = group(rep, "cartpole_continuous", "cdm");
  EXPECT_EQ(g.reached_max, 3);
  EXPECT_NEAR(g.held_fraction, (2.0 / 3 + 1.0 / 4) / 2, 1e-12);
  EXPECT_NEAR(g.deepest_drop, (10 + 136.2) / 2, 1e-9);
  EXPECT_THAT(rep.markdown, HasSubstr("Holding the maximum (200)"));
  EXPECT_THAT(rep.markdown, HasSubstr("| cdm | 1 | 1000 | 0.25 | 136.2 |"));
  EXPECT_THAT(rep.markdown, HasSubstr("| cdm | 2 | never | — | — |"));
  EXPECT_THAT(rep.markdown, HasSubstr("| cdm | 3 | 5000 | — | — |"));
  // Provenance: the commit, its tree state and the build, named once for the four runs.
  EXPECT_THAT(rep.markdown, HasSubstr("## Provenance"));
  EXPECT_THAT(rep.markdown, HasSubstr("| 4 | commit `0123abc (modified)`, Release build, GEMM onednn, BLAS kernel Zen, "
                                      "CPU Test CPU (vector path avx2) |"));
}

TEST(Report, TheHeldFractionIsComparedWithTheReferencesSeedBySeed) {
  cdm::test::TempDir tmp;
  // Held fractions after the first 200 (of the three evaluations after it): cdm 3/3, 2/3, 3/3 and
  // sac 1/3, 2/3, 1/3 on seeds 0–2; sac's seed 3 has no cdm run to pair with.
  const std::vector<std::vector<double>> cdm_runs{
      {200, 200, 200, 200}, {200, 200, 150, 200}, {200, 199, 198, 200}};
  const std::vector<std::vector<double>> sac_runs{
      {200, 100, 200, 100}, {200, 200, 150, 200}, {200, 150, 150, 200}, {200, 200, 200, 200}};
  for (uint64_t s = 0; s < 3; ++s) write_run(tmp.path() / fmt::format("cdm-s{}", s), "cdm", "cartpole_continuous", s, cdm_runs[s]);
  for (uint64_t s = 0; s < 4; ++s) write_run(tmp.path() / fmt::format("sac-s{}", s), "sac", "cartpole_continuous", s, sac_runs[s]);
  auto o = options(tmp.path());
  o.out_dir = (tmp.path() / "report").string();
  const auto rep = write_report(o);
  const std::vector<double> cdm_held{1.0, 2.0 / 3, 1.0}, sac_held{1.0 / 3, 2.0 / 3, 1.0 / 3};
  std::vector<double> d;
  for (size_t i = 0; i < 3; ++i) d.push_back(sac_held[i] - cdm_held[i]);
  const auto sd = summarize(d);
  const double p = paired_t_p_value(sac_held, cdm_held);
  EXPECT_THAT(rep.markdown, HasSubstr("| method | runs that reached it | mean held fraction | Δ held vs cdm (paired)"));
  EXPECT_THAT(rep.markdown,
              HasSubstr(fmt::format("| sac | 4/4 | 0.58 | {:+.2f} [{:+.2f}, {:+.2f}] (3 seeds) | {:.3f} ({:.3f}) | {:.2f} |",
                                    sd.mean, sd.ci_low, sd.ci_high, p, p, detectable_difference(sd.std, 3))));
  EXPECT_THAT(rep.markdown, HasSubstr("| cdm | 3/3 | 0.89 | — | — | — |"));
}

TEST(Report, AGroupOfManySettingsIsNamedInTheFiguresByItsRunsVariant) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  cdm::test::TempDir tmp;
  const std::vector<std::string> literal{"contraction.loss_form=difference", "displacement.method=finite_difference",
                                         "displacement.loop=open", "metric.max_eigenvalue=0"};
  for (uint64_t s = 0; s < 2; ++s) {
    write_run(tmp.path() / "runs" / fmt::format("reacher-cdm-s{}", s), "cdm", "reacher", s, {-20, -8, -5});
    const auto dir = tmp.path() / "runs" / fmt::format("reacher-cdm_literal-s{}", s);
    write_run(dir, "cdm", "reacher", s, {-20, -9, -4});
    auto c = load_run_config(dir.string());
    for (const auto& kv : literal) cdm::config::apply_override(c, kv);
    std::ofstream(dir / "config.yaml") << cdm::config::to_yaml(c);
  }
  auto o = options(tmp.path() / "runs");
  o.plots = true;
  o.out_dir = (tmp.path() / "report").string();
  const auto rep = write_report(o);
  // The tables give the whole label; the figures the variant's name, so that the key fits.
  EXPECT_THAT(rep.markdown, HasSubstr("| cdm metric.max_eigenvalue=0 contraction.loss_form=difference displacement.method"));
  const auto gp = cdm::test::read_file(tmp.path() / "report" / "curves-reacher.gp");
  EXPECT_THAT(gp, HasSubstr("title 'cdm_literal'"));
  EXPECT_THAT(gp, HasSubstr("title 'cdm'"));
  EXPECT_THAT(gp, ::testing::Not(HasSubstr("title 'cdm contraction.loss_form")));
}

TEST(Report, ManyVariantsOfTheReferenceAreDrawnAsSmallMultiplesOfAtMostFive) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  cdm::test::TempDir tmp;
  write_run(tmp.path() / "runs" / "pendulum-cdm-s0", "cdm", "pendulum", 0, {-1400, -600, -170});
  write_alpha_variants(tmp.path() / "runs", {"0.9", "0.93", "0.97", "0.98", "0.99"});
  auto o = options(tmp.path() / "runs");
  o.plots = true;
  o.out_dir = (tmp.path() / "report").string();
  write_report(o);
  // Six groups, all of them cdm's: two panels, the reference in each, at most five lines in each.
  const auto panels = plot_lines(tmp.path() / "report" / "curves-pendulum.gp");
  EXPECT_EQ(panels.size(), 2u);
  for (const auto& line : panels) {
    EXPECT_LE(methods_in(line), 5u) << line;
    EXPECT_THAT(line, HasSubstr("title 'cdm'"));
  }
}

TEST(Report, RunsWithoutAFirstEvaluationAreLeftOutAndCounted) {
  cdm::test::TempDir tmp;
  const auto runs = tmp.path() / "sweep";
  write_run(runs / "a", "cdm", "pendulum", 0, {-900, -300});
  {  // a partly written last row (a writer mid-line) is not read
    std::ofstream m(runs / "a" / "metrics.csv", std::ios::app);
    m << "3,3000,3,-2";
  }
  // A run whose metrics.csv was just created, one with its header only, one without the file.
  for (const char* name : {"empty", "header", "none"}) {
    write_run(runs / name, "cdm", "pendulum", 1, {-500});
    fs::remove(runs / name / "summary.json");
  }
  std::ofstream(runs / "empty" / "metrics.csv", std::ios::trunc).flush();
  std::ofstream(runs / "header" / "metrics.csv", std::ios::trunc) << "iteration,env_steps,wall_s,eval_return,eval_return_std\n";
  fs::remove(runs / "none" / "metrics.csv");
  auto o = options(runs);
  o.out_dir = (tmp.path() / "report").string();
  const auto rep = write_report(o);
  ASSERT_EQ(rep.runs.size(), 1u);
  EXPECT_EQ(rep.runs[0].metrics.rows.size(), 2u);
  EXPECT_EQ(rep.skipped.size(), 3u);
  EXPECT_THAT(rep.markdown, HasSubstr("3 runs without a first evaluation left out"));
  // Nothing to report yet is an error that says so.
  auto only_started = options(runs / "header");
  try {
    build_report(only_started);
    FAIL() << "a report of no evaluation was made";
  } catch (const cdm::InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("has a first evaluation yet"));
  }
}


TEST(Report, TheCurvesDrawTheRandomPolicyAndAPublishedValueOnlyAtTheRunsBudget) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  cdm::test::TempDir tmp;
  // Reacher at 30,000 env steps, where TD3's published curve has a value, and at 25,000, where not.
  for (const int k : {30, 25}) {
    const auto runs = tmp.path() / fmt::format("runs{}", k);
    for (uint64_t s = 0; s < 2; ++s) {
      std::vector<double> returns(static_cast<size_t>(k), -5.0);
      returns.front() = -30.0;
      write_run(runs / fmt::format("reacher-cdm-s{}", s), "cdm", "reacher", s, returns);
      write_run(runs / fmt::format("reacher-td3-s{}", s), "td3", "reacher", s, returns);
    }
    auto o = options(runs);
    o.plots = true;
    o.out_dir = (tmp.path() / fmt::format("report{}", k)).string();
    write_report(o);
    const auto gp = cdm::test::read_file(tmp.path() / fmt::format("report{}", k) / "curves-reacher.gp");
    EXPECT_THAT(gp, HasSubstr("title 'random policy ("));
    if (k == 30) {
      EXPECT_THAT(gp, HasSubstr("title 'td3 published at 30.0k steps: -4.7"));
    } else {
      EXPECT_THAT(gp, ::testing::Not(HasSubstr("published"))) << gp;
    }
  }
}

TEST(Report, TheReferenceAndItsAblationAreDrawnOnTopWithAlphaSquaredOnTheEnergyRatio) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  cdm::test::TempDir tmp;
  const auto runs = tmp.path() / "runs";
  for (uint64_t s = 0; s < 2; ++s) {
    write_run(runs / fmt::format("pendulum-cdm-s{}", s), "cdm", "pendulum", s, {-1400, -600, -170});
    write_run(runs / fmt::format("pendulum-cdm_no_contraction-s{}", s), "cdm", "pendulum", s, {-1400, -620, -175}, 0.0);
    write_run(runs / fmt::format("pendulum-sac-s{}", s), "sac", "pendulum", s, {-1400, -700, -180});
    write_run(runs / fmt::format("pendulum-mbpo-s{}", s), "mbpo", "pendulum", s, {-1400, -650, -160});
    // CDM's runs log the model's energy ratio.
    for (const char* name : {"pendulum-cdm-s{}", "pendulum-cdm_no_contraction-s{}"}) {
      std::ofstream m(runs / fmt::format(name, s) / "metrics.csv");
      m << "iteration,env_steps,wall_s,eval_return,eval_return_std,beta_stab,energy_ratio\n"
        << "1,1000,1,-1400,1,0.1,1.5\n2,2000,2,-600,1,0.1,1.1\n3,3000,3,-170,1,0.1,0.8\n";
    }
  }
  auto o = options(runs);
  o.plots = true;
  o.out_dir = (tmp.path() / "report").string();
  write_report(o);
  const auto curves = plot_lines(tmp.path() / "report" / "curves-pendulum.gp");
  ASSERT_EQ(curves.size(), 1u);
  const auto& line = curves[0];
  // Drawn in order, the last on top: both CDM groups after both others.
  const auto last_other = std::max(line.find("title 'sac'"), line.find("title 'mbpo'"));
  ASSERT_NE(line.find("title 'sac'"), std::string::npos) << line;
  ASSERT_NE(line.find("title 'mbpo'"), std::string::npos) << line;
  EXPECT_GT(line.find("title 'cdm'"), last_other) << line;
  EXPECT_GT(line.find("title 'cdm stability.beta_stab_init=0'"), last_other) << line;
  const auto stability = cdm::test::read_file(tmp.path() / "report" / "stability-pendulum.gp");
  const auto alpha = cdm::experiments::make_run_config("cdm").settings<cdm::agents::CdmSettings>().contraction.alpha;
  EXPECT_THAT(stability, HasSubstr(fmt::format("title 'alpha^2 = {:.4g}'", alpha * alpha)));
}

TEST(Report, FiveGroupsOfTheReferenceBesideAnotherMethodStillMakePanelsOfAtMostFive) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "gnuplot is not installed";
  cdm::test::TempDir tmp;
  write_run(tmp.path() / "runs" / "pendulum-cdm-s0", "cdm", "pendulum", 0, {-1400, -600, -170});
  write_run(tmp.path() / "runs" / "pendulum-sac-s0", "sac", "pendulum", 0, {-1400, -700, -180});
  write_alpha_variants(tmp.path() / "runs", {"0.9", "0.93", "0.97", "0.99"});
  auto o = options(tmp.path() / "runs");
  o.plots = true;
  o.out_dir = (tmp.path() / "report").string();
  write_report(o);
  const auto panels = plot_lines(tmp.path() / "report" / "curves-pendulum.gp");
  EXPECT_EQ(panels.size(), 2u);
  bool sac = false;
  for (const auto& line : panels) {
    EXPECT_LE(methods_in(line), 5u) << line;
    EXPECT_THAT(line, HasSubstr("title 'cdm'"));
    sac = sac || line.find("title 'sac'") != std::string::npos;
  }
  EXPECT_TRUE(sac);
}

TEST(Report, AnEnvironmentWhereEveryMethodIsAtTheMaximumIsLeftOutOfTheAggregatesAndNamed) {
  cdm::test::TempDir tmp;
  const auto runs = tmp.path() / "runs";
  for (uint64_t s = 0; s < 2; ++s) {
    write_run(runs / fmt::format("cartpole-cdm-s{}", s), "cdm", "cartpole_continuous", s, {20, 200, 200});
    write_run(runs / fmt::format("cartpole-sac-s{}", s), "sac", "cartpole_continuous", s, {20, 199, 198});
    write_run(runs / fmt::format("pendulum-cdm-s{}", s), "cdm", "pendulum", s, {-1400, -600, -170});
    write_run(runs / fmt::format("pendulum-sac-s{}", s), "sac", "pendulum", s, {-1400, -700, -180});
  }
  auto o = options(runs);
  o.out_dir = (tmp.path() / "report").string();
  const auto rep = write_report(o);
  EXPECT_THAT(rep.markdown, HasSubstr("Left out: cartpole_continuous (every method's final mean within 2.5 % of the maximum return)"));
  EXPECT_THAT(rep.markdown, HasSubstr("| pendulum |")) << rep.markdown;
}
