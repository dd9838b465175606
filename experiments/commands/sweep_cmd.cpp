// `cdm sweep`: expand a grid file into runs and train them, locally or on Slurm.

#include <filesystem>
#include <iostream>
#include <memory>
#include <ostream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/core/file_lock.h"
#include "experiments/commands/commands.h"
#include "experiments/process.h"
#include "experiments/run.h"
#include "experiments/sweep/grid.h"
#include "experiments/sweep/sweep.h"

namespace fs = std::filesystem;

namespace cdm::experiments {
namespace {

struct SweepArgs {
  std::string grid;
  std::string scale;
  int jobs = 0;
  std::string backend = "local";
  std::string out;
  bool dry_run = false;
  std::string slurm_args;
  double poll_s = 10.0;
  int slurm_warning_s = 60;
};

// The path of the running program, which the runs use.
std::string this_program() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError("cannot find the cdm program's own path (/proc/self/exe)");
  return p.string();
}

std::string shell_words(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : " ") + shell_word(w);
  return s;
}

int run_sweep(const SweepArgs& a, std::ostream& out) {
  const auto grid = sweep::load_grid(a.grid, a.scale);
  std::string dir = a.out;
  if (dir.empty()) {
    dir = (fs::path("sweeps") / (fs::path(a.grid).stem().string() + (a.scale.empty() ? "" : "-" + a.scale))).string();
  }
  if (a.dry_run) {
    out << fmt::format("{} runs of {}{} into {}:\n", grid.runs.size(), a.grid,
                       a.scale.empty() ? "" : " (scale " + a.scale + ")", dir);
    for (const auto& run : grid.runs) {
      const auto run_dir = (fs::path(dir) / run.name).string();
      const char* state = "";
      switch (sweep::run_state(run_dir, run)) {
        case sweep::RunState::finished: state = "finished"; break;
        case sweep::RunState::started: state = "started"; break;
        case sweep::RunState::failed: state = "failed"; break;
        case sweep::RunState::absent: state = "new"; break;
      }
      out << fmt::format("  {:<9} {}\n            cdm {}\n", state, run.name, shell_words(run.train_args(run_dir)));
    }
    return 0;
  }
  sweep::SweepOptions o;
  o.out_dir = dir;
  o.program = this_program();
  o.jobs = a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  o.poll_s = a.poll_s;
  o.slurm_warning_s = a.slurm_warning_s;
  std::istringstream words(a.slurm_args);
  for (std::string w; words >> w;) o.slurm_args.push_back(w);
  fs::create_directories(dir);
  // One coordinator per sweep directory: a second is refused at once, naming the first.
  std::unique_ptr<FileLock> lock;
  try {
    lock = std::make_unique<FileLock>((fs::path(dir) / "sweep.lock").string());
  } catch (const LockedError& e) {
    throw InputError(fmt::format("sweep directory '{}' is in use by another `cdm sweep` (process {}); wait for it to "
                                 "end or stop it",
                                 dir, e.holder()));
  }
  const auto r = a.backend == "slurm" ? sweep::run_slurm(grid, o, std::cerr) : sweep::run_local(grid, o, std::cerr);
  if (r.interrupted) {
    throw InterruptedError(fmt::format("sweep interrupted: {} of {} runs finished; run the same command to resume it",
                                       r.skipped + r.finished, r.runs));
  }
  if (!r.failed.empty()) {
    std::string names;
    for (const auto& n : r.failed) names += (names.empty() ? "" : ", ") + n;
    throw Error(fmt::format("{} of {} runs failed ({}); their logs are DIR/sweep.log under {}; run the same command "
                            "to retry them",
                            r.failed.size(), r.runs, names, dir));
  }
  out << fmt::format("sweep: {} runs finished ({} by this sweep) in {}\n", r.runs, r.finished, dir);
  out << fmt::format("report: cdm report --runs {} --out {}\n", dir, (fs::path(dir) / "report").string());
  return 0;
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<SweepArgs>();
  auto* cmd = app.add_subcommand("sweep", "Train every run of a grid file (algorithms x environments x seeds x ...)");
  cmd->add_option("--grid", args->grid, "Grid file (YAML: base, axes, variants, when, scales)")->required();
  cmd->add_option("--scale", args->scale, "Scale of the grid to run (its `scales:` entry, e.g. cpu)");
  cmd->add_option("--jobs", args->jobs, "Runs at once (local backend; default: the number of cores)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--backend", args->backend, "local (a pool of processes) or slurm (one job array)")
      ->check(CLI::IsMember({"local", "slurm"}));
  cmd->add_option("--out", args->out, "Sweep directory, one run directory per run (default sweeps/<grid>[-<scale>])");
  cmd->add_flag("--dry-run", args->dry_run, "List the runs, their state and their commands; train nothing");
  cmd->add_option("--slurm-args", args->slurm_args, "Extra sbatch arguments, e.g. \"--partition=gpu --time=4:00:00\"");
  cmd->add_option("--slurm-warning", args->slurm_warning_s,
                  "Seconds before a Slurm task's time limit at which its run is checkpointed and the task requeued "
                  "to resume it (0: none)")
      ->check(CLI::Range(0, 86400));
  cmd->add_option("--poll", args->poll_s, "Seconds between Slurm status queries")->check(CLI::Range(0.1, 3600.0));
  cmd->callback([args, &action] { action = [args](std::ostream& out) { return run_sweep(*args, out); }; });
}

}  // namespace cdm::experiments
