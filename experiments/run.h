#pragma once
// A training run on disk: the run directory, its metrics, checkpoints and summary.
//
//   DIR/config.yaml      the resolved config
//   DIR/metrics.csv      one row per evaluation: kCommonMetricsColumns, `eval_cost` (the evaluation's
//                        mean cost per episode) when env.cost is on, then the algorithm's columns
//   DIR/summary.json     status (running, finished, failed, interrupted), preset, requested steps,
//                        final and best evaluation return (final cost with env.cost), env steps, wall
//                        time, start/end timestamps, versions, device; written with each checkpoint
//   DIR/log.txt          the log: start lines, each evaluation, the final evaluation or the error
//   DIR/lock             held (flock) by the process training the run: one writer per directory
//   DIR/checkpoints/latest.pt

#include <functional>
#include <string>
#include <vector>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/run_config.h"

namespace cdm::experiments {

// The first columns of every metrics.csv.
extern const char* const kCommonMetricsColumns;
// The header line of the metrics file of `algorithm`; `cost` adds the `eval_cost` column.
std::string metrics_header(const agents::Algorithm& algorithm, bool cost = false);

// How a run's config is assembled: the algorithm's defaults, then the preset, then the config file,
// then each override, then the flags.
struct ConfigRequest {
  std::string algo;         // "" = the last `--set algo=...`, else the config file's `algo`, else cdm
  std::string env;          // "" = keep env.name
  std::string preset;       // "" = the algorithm's default preset
  std::string config_file;  // YAML file ("" = none)
  std::vector<std::string> sets;  // `key=value` overrides
};
agents::RunConfig resolve_config(const ConfigRequest& request);

// How a run is started.
struct RunOptions {
  std::string out_dir;   // run directory
  bool resume = false;   // continue from DIR/checkpoints/latest.pt with DIR/config.yaml
  bool progress = true;  // progress display on stderr
  std::string preset;    // the preset the config was resolved with, for summary.json ("" = the default)
  // Called on the training thread after each evaluation's metrics row is written, with the
  // iteration and env steps of that row (for a caller watching the run; it may call request_stop()).
  std::function<void(int64_t iteration, int64_t env_steps)> on_evaluation;
};

// The exit status of a run stopped by SIGINT or SIGTERM (after its checkpoint).
constexpr int kExitInterrupted = 3;

// Thrown when a run stops on SIGINT/SIGTERM after writing its checkpoint; the message says how to
// resume it.
class InterruptedError : public Error {
 public:
  using Error::Error;
};

// Final numbers of a run.
struct RunSummary {
  double final_return = 0.0;
  double final_return_std = 0.0;
  double best_return = 0.0;
  double final_cost = 0.0;  // mean cost per episode of the final evaluation (env.cost)
  int64_t env_steps = 0;
  int64_t iterations = 0;
  double wall_s = 0.0;
};

// Trains `config` into `options.out_dir`. With resume, the config is read from the run directory
// except `steps`, which may extend the run (pass config.steps = 0 to keep the stored one; fewer
// steps than the run's is a ConfigError). The directory is locked for the duration (a second
// process is refused with the holder's PID); a directory without a checkpoint starts afresh, with
// or without resume. SIGINT/SIGTERM finish the current env step (the replay-buffer algorithms:
// its updates too; PPO and CPO: the current iteration), write a checkpoint and throw
// InterruptedError; resuming finishes the iteration as it would have gone uninterrupted. A second
// SIGINT exits at once with kExitInterrupted.
// Any other failure is logged to log.txt, marks summary.json `failed` and is rethrown.
RunSummary train_run(agents::RunConfig config, const RunOptions& options);
// Makes a running train_run() of this process stop as SIGINT (2) or SIGTERM (15) would.
void request_stop(int signal);

// The summary.json of a run directory.
struct SummaryFile {
  std::string path;
  std::string started;  // UTC, ISO 8601
  std::string preset;
  void write(const agents::RunConfig& config, const torch::Device& device, const RunSummary& summary,
             const std::string& status, const std::string& error) const;
};

// Reads DIR/config.yaml into the run config of the algorithm it names.
agents::RunConfig load_run_config(const std::string& dir);
// Path of the latest checkpoint of a run.
std::string checkpoint_path(const std::string& dir);
// Seed of every evaluation of a run (the training loop's and `cdm eval`'s default): derived from the
// run's seed alone, so that each evaluation starts from the same set of states and its returns are
// comparable across iterations (β_stab adapts to their differences).
uint64_t evaluation_seed(int64_t run_seed);

}  // namespace cdm::experiments
