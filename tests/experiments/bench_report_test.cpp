#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "experiments/bench_report.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

using namespace cdm;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

nlohmann::json sample_results() {
  return nlohmann::json::parse(R"({
    "context": {"num_cpus": 2, "mhz_per_cpu": 2096, "load_avg": [1.0, 1.0, 1.0], "date": "today",
                "allocator": "jemalloc", "blas_kernel": "Haswell", "gemm": "onednn"},
    "benchmarks": [
      {"name": "BM_CdmIteration/pendulum/min_time:3.000", "run_type": "iteration", "real_time": 3.3, "time_unit": "s"},
      {"name": "BM_CdmNoMetricIteration/pendulum", "run_type": "iteration", "real_time": 3000, "time_unit": "ms"},
      {"name": "BM_GemmRate/cdm_iteration/pendulum", "run_type": "iteration", "real_time": 1500, "time_unit": "ms",
       "flops": 3.0e11},
      {"name": "BM_GemmRate/cdm_no_metric_iteration/pendulum", "run_type": "iteration", "real_time": 1000,
       "time_unit": "ms", "flops": 2.0e11},
      {"name": "BM_CdmIterationPair/half_cheetah/min_time:6.000", "run_type": "iteration", "real_time": 3,
       "time_unit": "s", "cdm_ms": 2000, "no_metric_ms": 1000, "env_steps": 10000},
      {"name": "BM_StabilityTerm/jvp/3", "run_type": "iteration", "real_time": 3, "time_unit": "ms"},
      {"name": "BM_GemmRate/stability/3/1", "run_type": "iteration", "real_time": 2, "time_unit": "ms"},
      {"name": "BM_EnvStep/reacher", "run_type": "iteration", "real_time": 20, "time_unit": "us",
       "items_per_second": 49000},
      {"name": "BM_RawMjStep/reacher", "run_type": "iteration", "real_time": 20, "time_unit": "us",
       "items_per_second": 50000},
      {"name": "BM_EnsembleUpdate/17/6", "run_type": "iteration", "real_time": 16000000, "time_unit": "ns"},
      {"name": "BM_GemmRate/ensemble/17/6", "run_type": "iteration", "real_time": 10, "time_unit": "ms"},
      {"name": "BM_GemmLibrary/onednn_ensemble/17/6", "run_type": "iteration", "real_time": 10, "time_unit": "ms"},
      {"name": "BM_GemmLibrary/openblas_ensemble/17/6", "run_type": "iteration", "real_time": 22, "time_unit": "ms"},
      {"name": "BM_TrainSteps/cdm/pendulum/iterations:1/manual_time", "run_type": "iteration", "real_time": 0.5,
       "time_unit": "s"},
      {"name": "BM_TrainSteps/mbpo/pendulum/iterations:1/manual_time", "run_type": "iteration", "real_time": 250,
       "time_unit": "s"},
      {"name": "BM_TrainSteps/sac/pendulum/iterations:1/manual_time", "run_type": "iteration", "real_time": 0.25,
       "time_unit": "s"},
      {"name": "BM_EnsembleUpdate/17/6_mean", "run_type": "aggregate", "real_time": 1, "time_unit": "ns"}
    ]})");
}

}  // namespace

TEST(BenchReport, ReadsPeerTimings) {
  std::istringstream in("loading...\nensemble_update n=17 m=6 K=5 W=256 B=256: 48.000 ms/update\n"
                        "sac_update n=17 m=6 K=5 W=256 B=256: 9.300 ms/update\n");
  const auto p = experiments::parse_peer_output(in);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].what, "ensemble_update");
  EXPECT_EQ(p[0].n, 17);
  EXPECT_EQ(p[0].m, 6);
  EXPECT_DOUBLE_EQ(p[1].ms, 9.3);
  std::istringstream bad("ensemble_update n=x: fast ms/update\n");
  EXPECT_THROW(experiments::parse_peer_output(bad), InputError);
}

TEST(BenchReport, TimesInMillisecondsAndAggregatesSkipped) {
  const auto t = experiments::bench_timings(sample_results());
  EXPECT_DOUBLE_EQ(t.at("BM_CdmIteration/pendulum").ms, 3300.0);
  EXPECT_DOUBLE_EQ(t.at("BM_CdmIterationPair/half_cheetah").counters.at("no_metric_ms"), 1000.0);
  EXPECT_EQ(t.at("BM_CdmIterationPair/half_cheetah").counters.count("real_time"), 0u);
  EXPECT_DOUBLE_EQ(t.at("BM_EnvStep/reacher").ms, 0.02);
  EXPECT_DOUBLE_EQ(t.at("BM_EnsembleUpdate/17/6").ms, 16.0);
  EXPECT_EQ(t.count("BM_EnsembleUpdate/17/6_mean"), 0u);
  // Run options in the name are dropped.
  EXPECT_DOUBLE_EQ(t.at("BM_TrainSteps/cdm/pendulum").ms, 500.0);
  EXPECT_THROW(experiments::bench_timings(nlohmann::json::object()), InputError);
  auto bad = sample_results();
  bad["benchmarks"][0]["time_unit"] = "fortnight";
  EXPECT_THROW(experiments::bench_timings(bad), InputError);
}

TEST(BenchReport, MarkdownHoldsTheRatiosThatTheResultsSupport) {
  const std::vector<experiments::PeerTiming> peer{{"ensemble_update", 17, 6, 48.0}, {"sac_update", 17, 6, 9.3}};
  const auto md = experiments::bench_report_markdown(sample_results(), peer);
  EXPECT_THAT(md, HasSubstr("| CDM / CDM without metric and contraction term, iteration time, pendulum | 1.100 "
                            "(3300 ms / 3000 ms) | ≤ 1.575: 1.05 × the arithmetic floor 1.500 (300.0 / 200.0 GFLOP "
                            "of GEMM; the products alone take 1.500x) |"));
  // Without the floors' benchmarks the target says what is missing.
  // The pair timed alternately, from its counters; without the floors' benchmarks the target says
  // what is missing.
  EXPECT_THAT(md, HasSubstr("iteration time, half_cheetah | 2.000 (2000 ms / 1000 ms, alternating) | within 5 % "
                            "of its arithmetic floor (BM_GemmRate/cdm_*iteration not run) |"));
  EXPECT_THAT(md, HasSubstr("| stability term / its GEMM floor, n=3 m=1 | 1.50 (3.00 ms / 2.00 ms) |  |"));
  EXPECT_THAT(md, HasSubstr("| env / raw mj_step steps per second, reacher | 0.980 | ≥ 0.95 |"));
  EXPECT_THAT(md, HasSubstr("| PyTorch-Python peer / CDM, ensemble_update n=17 m=6 | 3.00 (48.00 ms / 16.00 ms) | ≥ 2.5 |"));
  EXPECT_THAT(md, HasSubstr("| ensemble update / its GEMM floor, n=17 m=6 | 1.60 (16.00 ms / 10.00 ms) | ≤ 1.5 |"));
  EXPECT_THAT(md, HasSubstr("| openblas / oneDNN GEMM time, the ensemble update's products | 2.20 (22.00 ms / 10.00 ms)"));
  EXPECT_THAT(md, Not(HasSubstr("eigen /")));
  EXPECT_THAT(md, HasSubstr("| CDM / MBPO, training time per 1,000 env steps at their presets, pendulum | 0.002 "
                            "(0.5 s / 250 s) | ≤ 1.23 (paper, RTX 3090: 1.23) |"));
  EXPECT_THAT(md, HasSubstr("| MBPO / SAC, training time per 1,000 env steps at their presets, pendulum | 1000 "
                            "(250 s / 0.25 s) | paper, RTX 3090: 1.62 |"));
  EXPECT_THAT(md, Not(HasSubstr("at their presets, half_cheetah")));
  // No SAC benchmark in the results: no SAC row.
  EXPECT_THAT(md, Not(HasSubstr("sac_update")));
  EXPECT_THAT(md, HasSubstr("allocator: jemalloc; BLAS kernel: Haswell; layers' GEMM: onednn"));
}

TEST(Cli, BenchReportErrorsNameTheFile) {
  cdm::test::TempDir dir;
  const auto missing = cdm::test::run_cli({"bench-report", "--results", (dir.path() / "none.json").string()});
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("none.json"));
  const auto path = dir.path() / "bad.json";
  { std::ofstream(path) << "{not json"; }
  const auto bad = cdm::test::run_cli({"bench-report", "--results", path.string()});
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("not valid JSON"));
  const auto good_path = dir.path() / "ok.json";
  { std::ofstream(good_path) << sample_results().dump(); }
  const auto ok = cdm::test::run_cli({"bench-report", "--results", good_path.string()});
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_THAT(ok.out, HasSubstr("| benchmark | time (ms) | items/s |"));
}
