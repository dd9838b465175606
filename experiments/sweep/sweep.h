#pragma once
// Running a grid's runs: each run is one `cdm train ... --out DIR/<run name> --resume` process, so
// a finished run is skipped, an interrupted one continues from its checkpoint and a run whose
// grid asks for more steps is extended. Two backends: a local pool of worker processes, and a
// Slurm job array (one task per run).

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "experiments/sweep/grid.h"

namespace cdm::experiments::sweep {

struct SweepOptions {
  std::string out_dir;   // the sweep's directory: one run directory per run
  std::string program;   // the `cdm` executable the runs use
  int jobs = 1;          // local: processes at once
  std::vector<std::string> slurm_args;  // slurm: extra `sbatch` arguments, passed through
  double poll_s = 10.0;  // slurm: seconds between status queries
  // slurm: seconds before a task's time limit at which its run is stopped at a checkpoint and the
  // task requeued to resume it (0: no warning; the task is killed at its limit and resubmitted once
  // when the sweep's array has ended)
  int slurm_warning_s = 60;
  int log_lines = 10;    // lines of a failed run's log shown
};

// Where a run stands, from its directory.
enum class RunState { absent, started, finished, failed };
// The state of the run in `dir` for `run`: finished only when summary.json says so and the run
// reached the grid's steps (fewer: it is to be extended).
RunState run_state(const std::string& dir, const GridRun& run);

struct SweepResult {
  int runs = 0;
  int skipped = 0;   // already finished before this sweep
  int finished = 0;  // finished by this sweep
  std::vector<std::string> failed;  // names of the runs that failed
  bool interrupted = false;
};

// One progress line: done / running / failed / remaining and the estimated time left.
struct Progress {
  int done = 0, running = 0, failed = 0, remaining = 0;
  double eta_s = -1.0;  // < 0: not yet known
  bool stopping = false;  // the sweep was told to stop: no time left is estimated
};
std::string progress_line(const Progress& p);

// The last `lines` lines of a text file ("" when unreadable).
std::string tail_lines(const std::string& path, int lines);
// The log a sweep's run writes its output to.
std::string run_log_path(const std::string& run_dir);

// Runs the grid with a local pool of `jobs` processes. SIGINT/SIGTERM stop every run at its next
// checkpoint and return with `interrupted`. Progress and failures go to `err`.
SweepResult run_local(const Grid& grid, const SweepOptions& options, std::ostream& err);
// The time limit in seconds that `sbatch` arguments give (--time=T, --time T, -t T, -tT; the last
// wins; -1: unlimited), nullopt when they give none. An unreadable time is an InputError.
std::optional<int64_t> slurm_time_limit_s(const std::vector<std::string>& sbatch_args);
// Runs the grid as a Slurm job array and waits for it (sbatch, squeue, sacct on PATH). A task
// warned `slurm_warning_s` before its time limit stops its run at a checkpoint and requeues itself;
// a task preempted or requeued by `scontrol requeue` checkpoints on Slurm's SIGTERM and resumes when
// Slurm restarts it; a task that fails otherwise is resubmitted once when the array has ended.
SweepResult run_slurm(const Grid& grid, const SweepOptions& options, std::ostream& err);

}  // namespace cdm::experiments::sweep
