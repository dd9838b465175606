#pragma once
// A training run on disk: the run directory, its metrics, checkpoints and summary.
//
//   DIR/config.yaml      the resolved config
//   DIR/metrics.csv      one row per evaluation (kMetricsHeader)
//   DIR/summary.json     final and best evaluation return, env steps, wall time, versions, device
//   DIR/log.txt          the log
//   DIR/checkpoints/latest.pt

#include <string>

#include "cdm/agents/agent.h"
#include "cdm/agents/train_config.h"

namespace cdm::experiments {

extern const char* const kMetricsHeader;

// Writes `text` to `path` through a temporary file and a rename, so readers see the old or the new
// file, never a part.
void write_text_atomic(const std::string& path, const std::string& text);

// How a run is started.
struct RunOptions {
  std::string out_dir;   // run directory
  bool resume = false;   // continue from DIR/checkpoints/latest.pt with DIR/config.yaml
  bool progress = true;  // progress display on stderr
};

// Final numbers of a run.
struct RunSummary {
  double final_return = 0.0;
  double final_return_std = 0.0;
  double best_return = 0.0;
  int64_t env_steps = 0;
  int64_t iterations = 0;
  double wall_s = 0.0;
};

// Trains `config` into `options.out_dir`. With resume, `config` is read from the run directory
// except `steps`, which may extend the run (pass config.steps = 0 to keep the stored one).
RunSummary train_run(agents::TrainConfig config, const RunOptions& options);

// Reads DIR/config.yaml into a TrainConfig.
agents::TrainConfig load_run_config(const std::string& dir);
// Path of the latest checkpoint of a run.
std::string checkpoint_path(const std::string& dir);

}  // namespace cdm::experiments
