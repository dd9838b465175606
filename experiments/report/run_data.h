#pragma once
// What a report reads of a run directory: its config, its summary and its metrics. Nothing is
// re-run; a run still training is read as far as it got.

#include <limits>
#include <string>
#include <vector>

#include "cdm/agents/run_config.h"
#include "experiments/algorithms.h"
#include "experiments/metrics_file.h"

namespace cdm::experiments::report {

// A measurement of a run's final checkpoint by another command: `cdm certify` (certificate.json) or
// `cdm eval --record` (evaluations.json).
struct Measurement {
  enum class Scale {
    kFraction,  // a fraction of states or starts, shown in %
    kRatio,     // a positive ratio (energy growth), compared on a log scale
    kPlain,     // a return, a rate
  };
  std::string name;  // e.g. "one-step, buffer, exact worst direction", "return, obs noise 0.1, 30 episodes"
  double value = 0.0;
  Scale scale = Scale::kPlain;
};

// A missing number: a column a run lacks, a statistic of too few runs.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct RunData {
  std::string dir;
  agents::RunConfig config = make_run_config("cdm");  // config.yaml
  std::string status;        // summary.json's status; "running" when there is no summary yet
  std::string preset;        // summary.json's preset ("" when unknown)
  double wall_s = 0.0;       // summary.json's wall time, else the last metrics row's
  Metrics metrics;           // metrics.csv (no rows when absent)
  // The last evaluation's mean return (NaN without one): summary.json's final evaluation when the
  // run finished, else the last metrics row's.
  double final_return = 0.0;
  double best_return = 0.0;  // the best evaluation mean return of the run (NaN without one)
  int64_t env_steps = 0;     // env steps of the last metrics row (0 without one)
  // Where the run came from (summary.json's `build` and `runtime`; "" when the summary predates them).
  std::string commit;        // the source's git commit, with " (modified)" when the tree had local changes
  std::string build_type;    // CMake build type
  std::string blas_kernel, gemm, cpu, vector_path;
  // certificate.json's and evaluations.json's values of the checkpoint at env_steps, in that order;
  // `stale_measurements` counts the files or entries of another checkpoint (left out).
  std::vector<Measurement> measurements;
  int stale_measurements = 0;

  bool finished() const { return status == "finished"; }
};

// Reads one run directory (config.yaml required; summary.json and metrics.csv optional). Throws
// cdm::InputError naming the directory and the file at fault.
RunData read_run(const std::string& dir);

// The run directories under `paths`: a path holding config.yaml is a run; any other directory is
// searched (to four levels) for runs. A path that does not exist, or holds no run, is an InputError.
// Sorted, without duplicates.
std::vector<std::string> find_run_dirs(const std::vector<std::string>& paths);

}  // namespace cdm::experiments::report
