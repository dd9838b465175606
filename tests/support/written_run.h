#pragma once
// Run directories written without training, for the tests of `cdm report` and what it reads.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cdm/core/config.h"
#include "experiments/algorithms.h"
#include "experiments/report/report.h"

namespace cdm::test {

// A finished run of `algo` on `env` with seed `seed` whose evaluations are `returns`, one every
// 1,000 env steps; `beta0` sets stability.beta_stab_init (a second group of cdm).
inline void write_run(const std::filesystem::path& dir, const std::string& algo, const std::string& env, uint64_t seed,
                      const std::vector<double>& returns, double beta0 = -1) {
  std::filesystem::create_directories(dir);
  auto c = experiments::make_run_config(algo);
  c.env.name = env;
  c.seed = seed;
  c.steps = static_cast<int64_t>(returns.size()) * 1000;
  if (beta0 >= 0) cdm::config::apply_override(c, fmt::format("stability.beta_stab_init={}", beta0));
  std::ofstream(dir / "config.yaml") << cdm::config::to_yaml(c);
  std::ofstream m(dir / "metrics.csv");
  m << "iteration,env_steps,wall_s,eval_return,eval_return_std\n";
  for (size_t i = 0; i < returns.size(); ++i) m << i + 1 << ',' << (i + 1) * 1000 << ',' << i + 1 << ',' << returns[i] << ",1\n";
  std::ofstream(dir / "summary.json") << fmt::format(
      R"({{"status": "finished", "final_eval_return": {}, "wall_s": 10, "preset": "efficient",
 "build": {{"commit": "0123abc", "modified": true, "build_type": "Release"}},
 "runtime": {{"blas_kernel": "Zen", "gemm": "onednn", "cpu": "Test CPU", "vector_path": "avx2"}}}})",
      returns.back());
}

// Report options for tests: the runs under `runs`, no figures, few bootstrap resamples and
// random-policy episodes; `out_dir` as given ("" for build_report alone).
inline experiments::report::ReportOptions quick_report_options(const std::filesystem::path& runs,
                                                               const std::filesystem::path& out_dir = {}) {
  experiments::report::ReportOptions o;
  o.runs = {runs.string()};
  o.out_dir = out_dir.string();
  o.plots = false;
  o.bootstrap_reps = 50;
  o.random_episodes = 2;
  return o;
}

}  // namespace cdm::test
