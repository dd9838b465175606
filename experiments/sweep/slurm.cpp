// The Slurm backend of `cdm sweep`: one job array per submission, each task one `cdm train` run.

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <map>
#include <optional>
#include <regex>
#include <ostream>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "cdm/core/atomic_file.h"
#include "cdm/core/error.h"
#include "cdm/core/stop_signals.h"
#include "experiments/process.h"
#include "experiments/run.h"
#include "experiments/sweep/sweep.h"

namespace fs = std::filesystem;

namespace cdm::experiments::sweep {
namespace {

// The array script: task i runs the grid's i-th run with its output appended to the run's log.
// The run is a child of the script, not exec'd, so that the script can act on Slurm's signals:
//  - USR1, sent `slurm_warning_s` before the time limit (sbatch --signal=B:USR1@S, to this shell
//    only): the script passes SIGTERM on (the run writes its checkpoint and exits with
//    kExitInterrupted) and requeues its own task, which resumes the run from that checkpoint;
//  - TERM, sent to every process of the task by scancel, by preemption and by `scontrol requeue`:
//    the run got it too; the script waits for the run's checkpoint and leaves the task to Slurm
//    (preemption and `scontrol requeue` put it back in the queue, scancel ends it).
std::string array_script(const Grid& grid, const SweepOptions& o) {
  std::string s = "#!/bin/bash\n# cdm sweep: task i of the job array trains run i of " + grid.source + "\n";
  s += fmt::format(
      "run_task() {{\n"
      "  \"$@\" &\n"
      "  local pid=$! rc requeue=0\n"
      "  trap 'requeue=1; kill -TERM \"$pid\" 2>/dev/null' USR1\n"
      "  trap 'kill -TERM \"$pid\" 2>/dev/null' TERM INT\n"
      "  wait \"$pid\"; rc=$?\n"
      "  # wait returns early when a trap runs; wait again until the run has exited.\n"
      "  while kill -0 \"$pid\" 2>/dev/null; do wait \"$pid\"; rc=$?; done\n"
      "  # Stopped by the warning: at its checkpoint (exit {}), or before its handler was installed\n"
      "  # (killed; it resumes from its last checkpoint).\n"
      "  if [ \"$requeue\" = 1 ] && [ \"$rc\" != 0 ]; then\n"
      "    echo \"cdm sweep: task $SLURM_JOB_ID stopped before its time limit; requeueing it to resume the run\"\n"
      "    scontrol requeue \"$SLURM_JOB_ID\" && exit 0\n"
      "  fi\n"
      "  exit \"$rc\"\n"
      "}}\n",
      kExitInterrupted);
  s += "case \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (size_t i = 0; i < grid.runs.size(); ++i) {
    const auto dir = fs::absolute(fs::path(o.out_dir) / grid.runs[i].name).string();
    std::string cmd = shell_quote(o.program);
    for (const auto& a : grid.runs[i].train_args(dir)) cmd += " " + shell_quote(a);
    s += fmt::format("  {})\n    exec >>{} 2>&1\n    run_task {}\n    ;;\n", i, shell_quote(run_log_path(dir)), cmd);
  }
  s += "esac\necho \"cdm sweep: no run for array task $SLURM_ARRAY_TASK_ID\" >&2\nexit 2\n";
  return s;
}

// Seconds of a Slurm time string: minutes, minutes:seconds, hours:minutes:seconds, days-hours,
// days-hours:minutes, days-hours:minutes:seconds; -1 for "infinite"/"unlimited"; nullopt for text
// that is none of these.
std::optional<int64_t> slurm_time_s(const std::string& t) {
  if (t == "infinite" || t == "INFINITE" || t == "unlimited" || t == "UNLIMITED") return -1;
  static const std::regex with_days(R"(^(\d+)-(\d+)(?::(\d+))?(?::(\d+))?$)");
  static const std::regex without_days(R"(^(\d+)(?::(\d+))?(?::(\d+))?$)");
  std::smatch m;
  const auto num = [&m](size_t i) { return m[i].matched ? std::stoll(m[i].str()) : 0LL; };
  if (std::regex_match(t, m, with_days)) return ((num(1) * 24 + num(2)) * 60 + num(3)) * 60 + num(4);
  if (!std::regex_match(t, m, without_days)) return std::nullopt;
  if (m[3].matched) return (num(1) * 60 + num(2)) * 60 + num(3);  // h:m:s
  return num(1) * 60 + num(2);                                     // m or m:s
}

std::string index_list(const std::vector<size_t>& indices) {
  std::string s;
  for (auto i : indices) s += (s.empty() ? "" : ",") + std::to_string(i);
  return s;
}

}  // namespace

std::optional<int64_t> slurm_time_limit_s(const std::vector<std::string>& args) {
  std::optional<int64_t> limit;
  for (size_t i = 0; i < args.size(); ++i) {
    const auto& a = args[i];
    std::string value;
    if (a.rfind("--time=", 0) == 0) {
      value = a.substr(7);
    } else if ((a == "--time" || a == "-t") && i + 1 < args.size()) {
      value = args[++i];
    } else if (a.rfind("-t", 0) == 0 && a.size() > 2 && a[2] != '-') {
      value = a.substr(2);
    } else {
      continue;
    }
    limit = slurm_time_s(value);
    if (!limit) throw InputError(fmt::format("--slurm-args: '{}' is not a Slurm time limit (minutes, minutes:seconds, "
                                             "hours:minutes:seconds, days-hours[:minutes[:seconds]])", value));
  }
  return limit;
}

SweepResult run_slurm(const Grid& grid, const SweepOptions& o, std::ostream& err) {
  if (const auto limit = slurm_time_limit_s(o.slurm_args); limit && *limit >= 0 && o.slurm_warning_s >= *limit) {
    throw InputError(fmt::format("--slurm-warning {} s is not below the tasks' time limit ({} s): each task would be "
                                 "stopped as it starts; give a smaller --slurm-warning or a longer --time",
                                 o.slurm_warning_s, *limit));
  }
  std::string out;
  if (run_shell("sbatch --version", out) != 0 || run_shell("squeue --version", out) != 0) {
    throw InputError("--backend slurm needs Slurm's sbatch and squeue on PATH (and a reachable slurmctld)");
  }
  if (o.program.empty() || !fs::exists(o.program)) {
    throw InputError(fmt::format("the cdm program '{}' to run the sweep's runs with does not exist", o.program));
  }
  SweepResult r;
  r.runs = static_cast<int>(grid.runs.size());
  const fs::path slurm_dir = fs::absolute(fs::path(o.out_dir) / "slurm");
  fs::create_directories(slurm_dir);
  const std::string script = (slurm_dir / "array.sh").string();
  write_text_atomic(script, array_script(grid, o));
  fs::permissions(script, fs::perms::owner_exec, fs::perm_options::add);

  std::vector<size_t> unfinished;
  for (size_t i = 0; i < grid.runs.size(); ++i) {
    const auto dir = (fs::path(o.out_dir) / grid.runs[i].name).string();
    if (run_state(dir, grid.runs[i]) == RunState::finished) {
      ++r.skipped;
    } else {
      fs::create_directories(dir);
      unfinished.push_back(i);
    }
  }
  if (r.skipped > 0) err << fmt::format("sweep: {} of {} runs already finished\n", r.skipped, r.runs);

  StopSignals signals;
  std::map<size_t, int> attempts;
  const auto start = std::chrono::steady_clock::now();
  while (!unfinished.empty()) {
    // --requeue: a preempted task goes back to the queue; --open-mode=append: a requeued task adds
    // to its output file instead of truncating it. The options of --slurm-args come after these
    // and win.
    std::string cmd = fmt::format("sbatch --parsable --job-name=cdm-sweep --output={} --open-mode=append --requeue",
                                  shell_quote((slurm_dir / "%A_%a.out").string()));
    if (o.slurm_warning_s > 0) cmd += fmt::format(" --signal=B:USR1@{}", o.slurm_warning_s);
    cmd += " --array=" + index_list(unfinished);
    for (const auto& a : o.slurm_args) cmd += " " + shell_quote(a);
    cmd += " " + shell_quote(script);
    if (run_shell(cmd, out) != 0) throw InputError(fmt::format("sbatch failed: {}", out));
    const std::string job = out.substr(0, out.find_first_of(";\n"));
    for (auto i : unfinished) ++attempts[i];
    const auto submitted = std::chrono::steady_clock::now();
    err << fmt::format("sweep: submitted job array {} ({} runs): {}\n", job, unfinished.size(), cmd);

    // Wait until squeue no longer lists a task of the array.
    std::string last;
    int empty_listings = 0;
    while (true) {
      if (StopSignals::caught() != 0) {
        err << fmt::format("sweep: stopped waiting; job array {} keeps running on the cluster (`scancel {}` stops "
                           "it); run the same command to follow it again or resume its runs\n",
                           job, job);
        r.interrupted = true;
        return r;
      }
      const int rc = run_shell(fmt::format("squeue -h -j {} -o '%i %T'", job), out);
      if (rc != 0 && out.find("Invalid job id") == std::string::npos) {
        throw InputError(fmt::format("squeue failed for job {}: {}", job, out));
      }
      int pending = 0, active = 0;
      std::istringstream lines(rc == 0 ? out : "");
      for (std::string id, state; lines >> id >> state;) {
        if (state == "PENDING") {
          // A pending remainder is listed as one line: JOB_[3-7,9%2]; count its indices.
          const auto b = id.find('['), e = id.find_first_of("%]");
          if (b == std::string::npos || e == std::string::npos) {
            ++pending;
            continue;
          }
          std::istringstream parts(id.substr(b + 1, e - b - 1));
          for (std::string part; std::getline(parts, part, ',');) {
            const auto dash = part.find('-');
            pending += dash == std::string::npos ? 1 : std::stoi(part.substr(dash + 1)) - std::stoi(part) + 1;
          }
        } else {
          ++active;
        }
      }
      // The array has ended when squeue lists none of its tasks twice, a few seconds apart: a task
      // that requeues itself can be missing from one listing while Slurm moves it back to the queue.
      if (pending + active == 0) {
        if (++empty_listings >= 2) break;
        std::this_thread::sleep_for(std::chrono::duration<double>(std::max(o.poll_s, 3.0)));
        continue;
      }
      empty_listings = 0;
      Progress p;
      int done_now = 0;
      for (auto i : unfinished) {
        done_now += run_state((fs::path(o.out_dir) / grid.runs[i].name).string(), grid.runs[i]) == RunState::finished;
      }
      p.done = r.skipped + r.finished + done_now;
      p.running = active;
      p.remaining = pending;
      p.failed = static_cast<int>(r.failed.size());
      // The cluster's throughput so far: finished runs per second since the submission.
      const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - submitted).count();
      if (done_now > 0) p.eta_s = waited / done_now * (pending + active);
      const std::string line = progress_line(p);
      if (line != last) err << line << std::endl;
      last = line;
      std::this_thread::sleep_for(std::chrono::duration<double>(o.poll_s));
    }

    // The tasks' outcomes from their run directories; sacct names the state of a failed one where
    // accounting is on.
    std::vector<size_t> again;
    for (auto i : unfinished) {
      const auto& run = grid.runs[i];
      const auto dir = (fs::path(o.out_dir) / run.name).string();
      if (run_state(dir, run) == RunState::finished) {
        ++r.finished;
        continue;
      }
      std::string state = "it did not finish";
      if (run_shell(fmt::format("sacct -n -P -X -j {}_{} -o State,ExitCode", job, i), out) == 0 && !out.empty()) {
        state = "sacct: " + out.substr(0, out.find('\n'));
      }
      if (attempts[i] < 2) {
        err << fmt::format("sweep: run {} (task {}_{}) failed ({}); resubmitting it once\n", run.name, job, i, state);
        again.push_back(i);
      } else {
        r.failed.push_back(run.name);
        err << fmt::format("sweep: run {} (task {}_{}) failed again ({}); the last lines of {}:\n", run.name, job, i,
                           state, run_log_path(dir));
        std::istringstream lines(tail_lines(run_log_path(dir), o.log_lines));
        for (std::string l; std::getline(lines, l);) err << "  | " << l << '\n';
      }
    }
    unfinished = again;
  }
  Progress p;
  p.done = r.skipped + r.finished;
  p.failed = static_cast<int>(r.failed.size());
  err << progress_line(p)
      << fmt::format(" ({:.0f} s)", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count())
      << std::endl;
  return r;
}

}  // namespace cdm::experiments::sweep
