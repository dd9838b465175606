#include "experiments/sweep/sweep.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdm/core/error.h"
#include "cdm/core/stop_signals.h"
#include "experiments/process.h"
#include "experiments/run.h"

extern char** environ;

namespace fs = std::filesystem;

namespace cdm::experiments::sweep {

RunState run_state(const std::string& dir, const GridRun& run) {
  const fs::path d(dir);
  std::ifstream in(d / "summary.json");
  if (!in) return fs::exists(d / "config.yaml") ? RunState::started : RunState::absent;
  try {
    const auto j = nlohmann::json::parse(in);
    const std::string status = j.value("status", "");
    if (status == "failed") return RunState::failed;
    if (status == "finished" && j.value("steps", int64_t{0}) >= run.config.steps) return RunState::finished;
  } catch (const nlohmann::json::exception&) {
  }
  return RunState::started;
}

std::string progress_line(const Progress& p) {
  std::string eta;
  if (p.stopping) {
    eta = "; stopping";
  } else if (p.remaining + p.running == 0) {
    eta = "";
  } else if (p.eta_s < 0) {
    eta = "; time left: known after the first run";
  } else if (p.eta_s < 90) {
    eta = fmt::format("; about {:.0f} s left", p.eta_s);
  } else if (p.eta_s < 5400) {
    eta = fmt::format("; about {:.0f} min left", p.eta_s / 60);
  } else {
    eta = fmt::format("; about {:.1f} h left", p.eta_s / 3600);
  }
  return fmt::format("sweep: {} done, {} running, {} failed, {} remaining{}", p.done, p.running, p.failed,
                     p.remaining, eta);
}

std::string tail_lines(const std::string& path, int lines) {
  std::ifstream in(path);
  if (!in) return "";
  std::deque<std::string> last;
  std::string line;
  while (std::getline(in, line)) {
    // The progress display rewrites its line with '\r': keep what was shown last.
    const auto cr = line.find_last_of('\r', line.size() > 1 ? line.size() - 2 : 0);
    if (cr != std::string::npos && cr + 1 < line.size()) line = line.substr(cr + 1);
    last.push_back(line);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string out;
  for (const auto& l : last) out += l + "\n";
  return out;
}

std::string run_log_path(const std::string& run_dir) { return (fs::path(run_dir) / "sweep.log").string(); }

namespace {

// Starts `program args...` with stdout and stderr appended to `log`, stdin from /dev/null.
pid_t spawn_logged(const std::string& program, const std::vector<std::string>& args, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  // The worker stops (SIGTERM: it checkpoints after its current env step) when this process dies,
  // even by SIGKILL: no orphan keeps training and holding its run's lock beside a later sweep.
  const std::string name = std::string(kStopWithParentVariable) + "=";
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    if (std::strncmp(*e, name.c_str(), name.size()) != 0) env_strings.push_back(*e);
  }
  env_strings.push_back(name + std::to_string(::getpid()));
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw InputError(fmt::format("cannot start '{}': {}", program, std::strerror(rc)));
  return pid;
}

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

SweepResult run_local(const Grid& grid, const SweepOptions& o, std::ostream& err) {
  if (o.jobs < 1) throw ConfigError(fmt::format("--jobs {}: at least one worker is needed", o.jobs));
  if (o.program.empty() || !fs::exists(o.program)) {
    throw InputError(fmt::format("the cdm program '{}' to run the sweep's runs with does not exist", o.program));
  }
  SweepResult r;
  r.runs = static_cast<int>(grid.runs.size());
  std::deque<const GridRun*> queue;
  for (const auto& run : grid.runs) {
    if (run_state((fs::path(o.out_dir) / run.name).string(), run) == RunState::finished) {
      ++r.skipped;
    } else {
      queue.push_back(&run);
    }
  }
  if (r.skipped > 0) err << fmt::format("sweep: {} of {} runs already finished\n", r.skipped, r.runs);

  struct Running {
    const GridRun* run;
    pid_t pid;
    Clock::time_point start;
  };
  std::set<std::string> resumed;  // runs already restarted once after their process died
  std::vector<Running> running;
  double done_s = 0.0, done_steps = 0.0;  // of the runs finished by this sweep: the rate of the estimate
  const auto progress = [&] {
    Progress p;
    p.done = r.skipped + r.finished;
    p.running = static_cast<int>(running.size());
    p.failed = static_cast<int>(r.failed.size());
    p.remaining = static_cast<int>(queue.size());
    p.stopping = r.interrupted;
    if (done_steps > 0) {
      const double rate = done_s / done_steps;
      double work = 0.0;
      for (const auto* q : queue) work += rate * static_cast<double>(q->config.steps);
      for (const auto& x : running) {
        work += std::max(0.0, rate * static_cast<double>(x.run->config.steps) - seconds_since(x.start));
      }
      p.eta_s = work / o.jobs;
    }
    err << progress_line(p) << std::endl;
  };

  StopSignals signals;
  bool forwarded = false;
  auto last_line = Clock::now();
  while (!queue.empty() || !running.empty()) {
    bool changed = false;
    if (StopSignals::caught() != 0) {
      r.interrupted = true;
      queue.clear();
      if (!forwarded) {
        err << "sweep: stopping: each running run writes its checkpoint and ends; run the same command to resume"
            << std::endl;
        for (const auto& x : running) ::kill(x.pid, SIGTERM);
        forwarded = true;
      }
    }
    while (!r.interrupted && static_cast<int>(running.size()) < o.jobs && !queue.empty()) {
      const GridRun* run = queue.front();
      queue.pop_front();
      const std::string dir = (fs::path(o.out_dir) / run->name).string();
      fs::create_directories(dir);
      running.push_back({run, spawn_logged(o.program, run->train_args(dir), run_log_path(dir)), Clock::now()});
      changed = true;
    }
    for (size_t i = 0; i < running.size();) {
      int status = 0;
      const pid_t got = ::waitpid(running[i].pid, &status, WNOHANG);
      if (got == 0) {
        ++i;
        continue;
      }
      const Running x = running[i];
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
      changed = true;
      const std::string dir = (fs::path(o.out_dir) / x.run->name).string();
      const int code = got < 0 ? -1 : WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      if (code == 0 && run_state(dir, *x.run) == RunState::finished) {
        ++r.finished;
        done_s += seconds_since(x.start);
        done_steps += static_cast<double>(x.run->config.steps);
      } else if (r.interrupted && code == kExitInterrupted) {
        // stopped at our request; its checkpoint is written
      } else if (!r.interrupted && code > 128 && resumed.insert(x.run->name).second) {
        // Killed by a signal (the OOM killer, a user): resumed from its checkpoint, once.
        err << fmt::format("sweep: run {} was killed ({}); resuming it from its checkpoint\n", x.run->name,
                           strsignal(code - 128));
        queue.push_front(x.run);
      } else {
        r.failed.push_back(x.run->name);
        err << fmt::format("sweep: run {} failed (exit {}); the last lines of {}:\n", x.run->name, code,
                           run_log_path(dir));
        std::istringstream lines(tail_lines(run_log_path(dir), o.log_lines));
        for (std::string l; std::getline(lines, l);) err << "  | " << l << '\n';
      }
    }
    if (changed || seconds_since(last_line) >= 60.0) {
      progress();
      last_line = Clock::now();
    }
    if (!changed) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return r;
}

}  // namespace cdm::experiments::sweep
