// `cdm sweep` and `cdm report` end to end: the installed program runs the sweeps (its runs are
// processes of it), the report is checked against a recomputation from the run directories.

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cdm/core/file_lock.h"
#include "experiments/metrics_file.h"
#include "experiments/process.h"
#include "experiments/report/statistics.h"
#include "tests/support/metrics_rows.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"
#include "tests/support/read_file.h"

extern char** environ;

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using cdm::test::read_file;

namespace {

const std::string kCdm = std::string(CDM_BINARY_DIR) + "/bin/cdm";

// Starts the cdm program with `args`, its output to `log`.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> argv{const_cast<char*>(kCdm.c_str())};
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, kCdm.c_str(), &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

struct Ran {
  int code;
  std::string output;
};

Ran cdm_program(const std::vector<std::string>& args, const fs::path& log) {
  const int code = wait_exit(start(args, log));
  return {code, read_file(log)};
}

// Tiny CDM runs on Pendulum (a few seconds each).
const char* const kTinyBase = R"(base:
  env.name: pendulum
  steps: 400
  eval.episodes: 2
  schedule.warmup_steps: 200
  schedule.iteration_steps: 100
  schedule.model_updates: 3
  schedule.metric_updates: 3
  schedule.rollout_batch: 50
  schedule.batch_size: 32
  sac.hidden_width: 16
  sac.batch_size: 32
  model.hidden: 16
  metric.hidden: 8
)";

std::string summary_status(const fs::path& run) {
  std::ifstream in(run / "summary.json");
  if (!in) return "";
  return nlohmann::json::parse(in).value("status", "");
}

// Splits a CSV line (no quoting).
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

// Two SAC runs on Pendulum of a few seconds each, checkpointed every iteration.
const char* const kTwoSacRuns = R"(base:
  algo: sac
  env.name: pendulum
  steps: 3000
  eval.episodes: 1
  schedule.warmup_steps: 100
  schedule.iteration_steps: 100
  sac.hidden_width: 16
  sac.batch_size: 32
axes: {seed: [0, 1]}
)";
const std::vector<std::string> kSacRunNames{"pendulum-sac-s0", "pendulum-sac-s1"};

bool wait_for(const std::function<bool()>& condition, double seconds) {
  for (int i = 0; i < static_cast<int>(seconds * 10); ++i) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return condition();
}

// Whether some process holds the lock of `path` (its PID, else 0). The probe takes the lock for an
// instant when it is free: call it only where no process is about to take it.
long lock_holder(const fs::path& path) {
  if (!fs::exists(path)) return 0;
  try {
    cdm::FileLock probe(path.string());
    return 0;
  } catch (const cdm::LockedError& e) {
    return e.holder() > 0 ? e.holder() : -1;
  }
}

}  // namespace

TEST(Sweep, AFourRunLocalSweepTrainsEveryRunAndItsReportRecomputesFromThem) {
  cdm::test::TempDir tmp;
  const auto grid = tmp.write("grid.yaml", std::string(kTinyBase) + R"(axes:
  seed: [0, 1]
variants:
  cdm: {algo: cdm}
  cdm_no_contraction: {algo: cdm, stability.beta_stab_init: 0}
)");
  const auto out = tmp.path() / "sweep";
  const auto first = cdm_program({"sweep", "--grid", grid, "--out", out.string(), "--jobs", "2"}, tmp.path() / "a.log");
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_THAT(first.output, HasSubstr("sweep: 4 done, 0 running, 0 failed, 0 remaining"));
  EXPECT_THAT(first.output, HasSubstr("2 running"));
  const std::vector<std::string> runs{"pendulum-cdm-s0", "pendulum-cdm-s1", "pendulum-cdm_no_contraction-s0",
                                      "pendulum-cdm_no_contraction-s1"};
  for (const auto& r : runs) {
    EXPECT_EQ(summary_status(out / r), "finished") << r;
    EXPECT_TRUE(fs::exists(out / r / "checkpoints" / "latest.pt")) << r;
    EXPECT_THAT(read_file(out / r / "config.yaml"), HasSubstr("steps: 400")) << r;
  }
  EXPECT_THAT(read_file(out / "pendulum-cdm_no_contraction-s1" / "config.yaml"), HasSubstr("beta_stab_init: 0\n"));
  // A second sweep finds everything done.
  const auto again = cdm_program({"sweep", "--grid", grid, "--out", out.string()}, tmp.path() / "b.log");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("4 of 4 runs already finished"));

  const auto report_dir = tmp.path() / "report";
  const auto rep = cdm::test::run_cli({"report", "--runs", out.string(), "--out", report_dir.string()});
  ASSERT_EQ(rep.code, 0) << rep.err;
  const auto md = read_file(report_dir / "report.md");
  EXPECT_THAT(md, HasSubstr("## pendulum"));
  EXPECT_THAT(md, HasSubstr("| cdm | 2 | 400 |"));
  EXPECT_THAT(md, HasSubstr("| cdm stability.beta_stab_init=0 | 2 | 400 |"));
  EXPECT_THAT(md, HasSubstr("## Normalised scores"));
  for (const char* png : {"curves-pendulum.png", "final-returns.png", "stability-pendulum.png", "profiles.png"}) {
    const auto bytes = read_file(report_dir / png);
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << png;
    EXPECT_GT(bytes.size(), 5000u) << png;
    EXPECT_THAT(md, HasSubstr(std::string("(") + png + ")"));
  }

  // Recompute the table from the run directories.
  std::map<std::string, std::vector<double>> finals, bests;
  for (const auto& r : runs) {
    std::ifstream in(out / r / "summary.json");
    const auto j = nlohmann::json::parse(in);
    const std::string label = r.find("no_contraction") != std::string::npos ? "cdm stability.beta_stab_init=0" : "cdm";
    finals[label].push_back(j["final_eval_return"].get<double>());
    const auto m = cdm::experiments::read_metrics_file((out / r / "metrics.csv").string());
    double best = -1e300;
    for (double x : m.column("eval_return")) best = std::max(best, x);
    bests[label].push_back(best);
  }
  std::ifstream csv(report_dir / "groups.csv");
  std::string line;
  std::getline(csv, line);
  const auto header = fields(line);
  const auto col = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  int rows = 0;
  const double t975_1 = 12.706204736174703;  // Student's t, 0.975 quantile, one degree of freedom
  for (; std::getline(csv, line); ++rows) {
    const auto f = fields(line);
    const std::string label = f[col("label")];
    ASSERT_EQ(finals.count(label), 1u) << label;
    const auto& x = finals[label];
    const double mean = (x[0] + x[1]) / 2, sd = std::fabs(x[0] - x[1]) / std::sqrt(2.0);
    EXPECT_NEAR(std::stod(f[col("final_mean")]), mean, 1e-6 * (1 + std::fabs(mean))) << label;
    EXPECT_NEAR(std::stod(f[col("final_std")]), sd, 1e-6 * (1 + sd)) << label;
    const double half = t975_1 * sd / std::sqrt(2.0);
    EXPECT_NEAR(std::stod(f[col("final_ci_low")]), mean - half, 1e-6 * (1 + std::fabs(mean) + half)) << label;
    EXPECT_NEAR(std::stod(f[col("final_ci_high")]), mean + half, 1e-6 * (1 + std::fabs(mean) + half)) << label;
    const auto& b = bests[label];
    EXPECT_NEAR(std::stod(f[col("best_mean")]), (b[0] + b[1]) / 2, 1e-6 * (1 + std::fabs(b[0]))) << label;
    EXPECT_EQ(f[col("runs")], "2");
    if (label == "cdm") {
      EXPECT_EQ(f[col("p_value")], "");
    } else {
      EXPECT_NEAR(std::stod(f[col("p_value")]),
                  cdm::experiments::report::welch_p_value(finals[label], finals["cdm"]), 1e-9);
    }
    // The table shows the same mean, one decimal.
    EXPECT_THAT(md, HasSubstr(fmt::format("| {} | 2 | 400 | {:.1f} ± {:.1f} |", label, mean, sd))) << label;
  }
  EXPECT_EQ(rows, 2);
}

TEST(Sweep, AFailedRunIsReportedWithItsLogAndDoesNotStopTheOthers) {
  cdm::test::TempDir tmp;
  // A device that no machine has: the run fails when it starts, after the grid was checked.
  const auto grid = tmp.write("grid.yaml", R"(base: {env.name: pendulum, steps: 300, eval.episodes: 1}
axes: {seed: [0]}
variants:
  gpu: {algo: td3, device: "cuda:63"}
  td3: {algo: td3, schedule.warmup_steps: 100, schedule.iteration_steps: 100}
)");
  const auto out = tmp.path() / "sweep";
  const auto r = cdm_program({"sweep", "--grid", grid, "--out", out.string(), "--jobs", "1"}, tmp.path() / "a.log");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sweep: run pendulum-gpu-s0 failed (exit 1); the last lines of"));
  EXPECT_THAT(r.output, HasSubstr("  | error: device 'cuda:63' requested"));
  EXPECT_THAT(r.output, HasSubstr("error: 1 of 2 runs failed (pendulum-gpu-s0)"));
  EXPECT_EQ(summary_status(out / "pendulum-td3-s0"), "finished");
}

TEST(Sweep, AnInterruptedSweepResumesItsRunsFromTheirCheckpoints) {
  cdm::test::TempDir tmp;
  const auto grid = tmp.write("grid.yaml", kTwoSacRuns);
  const auto out = tmp.path() / "sweep";
  const pid_t pid = start({"sweep", "--grid", grid, "--out", out.string(), "--jobs", "2"}, tmp.path() / "a.log");
  // Stop it once both runs have a checkpoint.
  wait_for([&] {
    return fs::exists(out / kSacRunNames[0] / "checkpoints" / "latest.pt") &&
           fs::exists(out / kSacRunNames[1] / "checkpoints" / "latest.pt");
  }, 60);
  ::kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 3) << read_file(tmp.path() / "a.log");
  const auto log = read_file(tmp.path() / "a.log");
  EXPECT_THAT(log, HasSubstr("sweep: stopping"));
  EXPECT_THAT(log, HasSubstr("run the same command to resume it"));
  const auto again = cdm_program({"sweep", "--grid", grid, "--out", out.string(), "--jobs", "2"}, tmp.path() / "b.log");
  ASSERT_EQ(again.code, 0) << again.output;
  for (const char* r : {"pendulum-sac-s0", "pendulum-sac-s1"}) {
    EXPECT_EQ(summary_status(out / r), "finished");
    const auto m = cdm::experiments::read_metrics_file((out / r / "metrics.csv").string());
    EXPECT_EQ(m.rows.size(), 30u) << r;  // one row per iteration, none twice
  }
}


TEST(Sweep, ASecondCoordinatorOnOneDirectoryIsRefusedNamingTheFirst) {
  cdm::test::TempDir tmp;
  const auto grid = tmp.write("grid.yaml", kTwoSacRuns);
  const auto out = tmp.path() / "sweep";
  const pid_t first = start({"sweep", "--grid", grid, "--out", out.string(), "--jobs", "1"}, tmp.path() / "a.log");
  // Its first run's directory exists once it holds the sweep's lock.
  ASSERT_TRUE(wait_for([&] { return fs::exists(out / kSacRunNames[0]); }, 60)) << read_file(tmp.path() / "a.log");
  EXPECT_EQ(lock_holder(out / "sweep.lock"), first);
  const auto second = cdm_program({"sweep", "--grid", grid, "--out", out.string(), "--jobs", "1"}, tmp.path() / "b.log");
  EXPECT_EQ(second.code, 1);
  EXPECT_THAT(second.output, HasSubstr(fmt::format("is in use by another `cdm sweep` (process {})", first)));
  ::kill(first, SIGTERM);
  EXPECT_EQ(wait_exit(first), 3) << read_file(tmp.path() / "a.log");
}

TEST(Sweep, AKilledWorkerIsResumedAndAKilledCoordinatorsWorkersStop) {
  cdm::test::TempDir tmp;
  const auto grid = tmp.write("grid.yaml", kTwoSacRuns);
  const auto whole = tmp.path() / "whole";
  ASSERT_EQ(cdm_program({"sweep", "--grid", grid, "--out", whole.string(), "--jobs", "2"}, tmp.path() / "w.log").code, 0);
  const auto same_as_whole = [&](const fs::path& out) {
    for (const auto& r : kSacRunNames) {
      EXPECT_EQ(summary_status(out / r), "finished") << r;
      EXPECT_EQ(cdm::test::metrics_without_timings(out / r / "metrics.csv"),
                cdm::test::metrics_without_timings(whole / r / "metrics.csv"))
          << r;
    }
  };

  // A worker killed as the OOM killer kills: the sweep resumes its run from its checkpoint.
  const auto a = tmp.path() / "a";
  const pid_t sweep_a = start({"sweep", "--grid", grid, "--out", a.string(), "--jobs", "2"}, tmp.path() / "a.log");
  ASSERT_TRUE(wait_for([&] { return fs::exists(a / kSacRunNames[0] / "checkpoints" / "latest.pt"); }, 120));
  const long worker = lock_holder(a / kSacRunNames[0] / "lock");
  ASSERT_GT(worker, 0);
  ::kill(static_cast<pid_t>(worker), SIGKILL);
  EXPECT_EQ(wait_exit(sweep_a), 0) << read_file(tmp.path() / "a.log");
  EXPECT_THAT(read_file(tmp.path() / "a.log"),
              HasSubstr("sweep: run pendulum-sac-s0 was killed (Killed); resuming it from its checkpoint"));
  same_as_whole(a);

  // The coordinator killed: its workers stop with a checkpoint (none keeps training or holds its
  // run's lock), and the same command finishes the sweep.
  const auto b = tmp.path() / "b";
  const pid_t sweep_b = start({"sweep", "--grid", grid, "--out", b.string(), "--jobs", "2"}, tmp.path() / "b.log");
  ASSERT_TRUE(wait_for([&] {
    return fs::exists(b / kSacRunNames[0] / "checkpoints" / "latest.pt") &&
           fs::exists(b / kSacRunNames[1] / "checkpoints" / "latest.pt");
  }, 120));
  ::kill(sweep_b, SIGKILL);
  EXPECT_EQ(wait_exit(sweep_b), 128 + SIGKILL);
  for (const auto& r : kSacRunNames) {
    EXPECT_TRUE(wait_for([&] { return lock_holder(b / r / "lock") == 0; }, 60)) << r << " is still trained by an orphan";
    const auto status = summary_status(b / r);
    EXPECT_TRUE(status == "interrupted" || status == "finished") << r << ": " << status;
  }
  const auto again = cdm_program({"sweep", "--grid", grid, "--out", b.string(), "--jobs", "2"}, tmp.path() / "c.log");
  ASSERT_EQ(again.code, 0) << again.output;
  same_as_whole(b);
}

TEST(Sweep, AReportMadeWhileTheSweepWritesNeverFails) {
  cdm::test::TempDir tmp;
  const auto grid = tmp.write("grid.yaml", kTwoSacRuns);
  const auto out = tmp.path() / "sweep";
  const pid_t sweep = start({"sweep", "--grid", grid, "--out", out.string(), "--jobs", "2"}, tmp.path() / "a.log");
  int made = 0, skipped_some = 0, attempts = 0;
  int status = 0;
  while (::waitpid(sweep, &status, WNOHANG) == 0) {
    if (!fs::exists(out)) continue;
    const auto r = cdm::test::run_cli({"report", "--runs", out.string(), "--out", (tmp.path() / "r").string(),
                                       "--bootstrap", "20", "--random-episodes", "1"});
    ++attempts;
    if (r.code == 0) {
      ++made;
      if (r.out.find("without a first evaluation yet") != std::string::npos) ++skipped_some;
    } else {
      // Only before any run has evaluated may it refuse, and then it says so.
      EXPECT_THAT(r.err, ::testing::AnyOf(HasSubstr("has a first evaluation yet"), HasSubstr("holds no run directory")))
          << r.err;
      EXPECT_EQ(made, 0) << r.err;
    }
  }
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_file(tmp.path() / "a.log");
  EXPECT_GT(made, 0) << attempts << " attempts";
  RecordProperty("reports", made);
  RecordProperty("reports_with_skipped_runs", skipped_some);
}

TEST(Sweep, AFullDiskFailsItsRunsWithoutDamageAndTheSameCommandFinishesOnceSpaceIsFreed) {
  cdm::test::TempDir tmp;
  const auto grid = tmp.write("grid.yaml", kTwoSacRuns);
  const auto whole = tmp.path() / "whole";
  ASSERT_EQ(cdm_program({"sweep", "--grid", grid, "--out", whole.string(), "--jobs", "2"}, tmp.path() / "w.log").code, 0);
  // A filesystem of 256 KiB: not even one run fits, whatever the other does (its last checkpoint,
  // about 150 KB, is written beside the previous one before that is replaced).
  const auto disk = tmp.path() / "disk";
  fs::create_directories(disk);
  std::string out_text;
  if (cdm::experiments::run_shell("mount -t tmpfs -o size=256k tmpfs '" + disk.string() + "' 2>&1", out_text) != 0) {
    GTEST_SKIP() << "no small filesystem can be made here (mount -t tmpfs: " << out_text << ")";
  }
  struct Unmount {
    fs::path p;
    ~Unmount() {
      std::string ignored;
      cdm::experiments::run_shell("umount '" + p.string() + "'", ignored);
    }
  } unmount{disk};
  const auto out = disk / "sweep";
  const auto full = cdm_program({"sweep", "--grid", grid, "--out", out.string(), "--jobs", "2"}, tmp.path() / "a.log");
  EXPECT_EQ(full.code, 1) << full.output;
  EXPECT_THAT(full.output, HasSubstr("runs failed"));
  for (const auto& r : kSacRunNames) {  // each run's error names the file it could not write
    EXPECT_THAT(full.output, ::testing::ContainsRegex("error: cannot write '[^']*" + r + "/[^']*': No space left on device"))
        << r;
  }
  // Every checkpoint left behind loads.
  for (const auto& r : kSacRunNames) {
    if (!fs::exists(out / r / "checkpoints" / "latest.pt")) continue;
    const auto ev = cdm_program({"eval", "--run", (out / r).string(), "--episodes", "1"}, tmp.path() / "e.log");
    EXPECT_EQ(ev.code, 0) << r << ": " << ev.output;
  }
  // Space freed: the same command finishes the sweep with the uninterrupted sweep's metrics.
  ASSERT_EQ(cdm::experiments::run_shell("mount -o remount,size=16m '" + disk.string() + "' 2>&1", out_text), 0)
      << out_text;
  const auto again = cdm_program({"sweep", "--grid", grid, "--out", out.string(), "--jobs", "2"}, tmp.path() / "b.log");
  ASSERT_EQ(again.code, 0) << again.output;
  for (const auto& r : kSacRunNames) {
    EXPECT_EQ(summary_status(out / r), "finished") << r;
    EXPECT_EQ(cdm::test::metrics_without_timings(out / r / "metrics.csv"),
              cdm::test::metrics_without_timings(whole / r / "metrics.csv"))
        << r;
  }
}

TEST(Sweep, DryRunListsTheRunsTheirStateAndCommands) {
  cdm::test::TempDir tmp;
  const auto grid = tmp.write("grid.yaml", "base: {algo: sac, steps: 500}\naxes: {seed: [0, 1], env.name: [pendulum]}\n");
  const auto r = cdm::test::run_cli({"sweep", "--grid", grid, "--out", (tmp.path() / "s").string(), "--dry-run"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("2 runs of " + grid));
  EXPECT_THAT(r.out, HasSubstr("new       pendulum-sac-s1"));
  EXPECT_THAT(r.out, HasSubstr("cdm train --algo sac --env pendulum --seed 1 --steps 500 --out"));
  EXPECT_FALSE(fs::exists(tmp.path() / "s" / "pendulum-sac-s0"));
  const auto bad = cdm::test::run_cli({"sweep", "--grid", tmp.write("bad.yaml", "axes: {algo: [nosuch]}\n")});
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("nosuch"));
}

TEST(Report, OneRunDirectoryEvenStillTrainingGetsItsOwnFigure) {
  cdm::test::TempDir tmp;
  const auto run = tmp.path() / "run";
  const auto t = cdm::test::run_cli(
      {"train", "--env", "pendulum", "--steps", "400", "--out", run.string(), "--set", "schedule.warmup_steps=200",
       "--set", "schedule.iteration_steps=100", "--set", "schedule.model_updates=3", "--set",
       "schedule.metric_updates=3", "--set", "schedule.rollout_batch=50", "--set", "eval.episodes=1", "--set",
       "sac.hidden_width=16", "--set", "sac.batch_size=32", "--set", "schedule.batch_size=32", "--set",
       "model.hidden=16", "--set", "metric.hidden=8"});
  ASSERT_EQ(t.code, 0) << t.err;
  // As a run in progress: its summary says running and its last row is being written.
  {
    std::ifstream in(run / "summary.json");
    auto j = nlohmann::json::parse(in);
    j["status"] = "running";
    std::ofstream(run / "summary.json") << j.dump();
    std::ofstream(run / "metrics.csv", std::ios::app) << "5,500,1.0,-1";
  }
  const auto rep = cdm::test::run_cli({"report", "--runs", run.string(), "--out", (tmp.path() / "r").string()});
  ASSERT_EQ(rep.code, 0) << rep.err;
  const auto md = read_file(tmp.path() / "r" / "report.md");
  EXPECT_THAT(md, HasSubstr("| `" + run.string() + "` | cdm | pendulum | running | 400 |"));
  EXPECT_THAT(md, HasSubstr("![the run's curves](run.png)"));
  const auto png = read_file(tmp.path() / "r" / "run.png");
  EXPECT_EQ(png.substr(0, 4), std::string("\x89PNG", 4));
  EXPECT_GT(png.size(), 10000u);
  // The figure's data and script are kept beside it.
  EXPECT_THAT(read_file(tmp.path() / "r" / "run.gp"), HasSubstr("beta_stab"));
  EXPECT_TRUE(fs::exists(tmp.path() / "r" / "run.dat"));
}

TEST(Report, BadInputIsAnErrorNamingIt) {
  cdm::test::TempDir tmp;
  const auto out = (tmp.path() / "r").string();
  auto r = cdm::test::run_cli({"report", "--runs", (tmp.path() / "nosuch").string(), "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("nosuch' does not exist"));
  fs::create_directories(tmp.path() / "empty");
  r = cdm::test::run_cli({"report", "--runs", (tmp.path() / "empty").string(), "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("holds no run directory"));
  const auto run = tmp.path() / "run";
  fs::create_directories(run);
  std::ofstream(run / "config.yaml") << "algo: sac\nsteps: 100\n";
  std::ofstream(run / "metrics.csv") << "iteration,env_steps,wall_s,eval_return\n1,100,0.5,abc\n";
  r = cdm::test::run_cli({"report", "--runs", run.string(), "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("metrics.csv' line 2: eval_return 'abc' is not a number"));
  std::ofstream(run / "config.yaml") << "algo: nosuch\n";
  r = cdm::test::run_cli({"report", "--runs", run.string(), "--out", out});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("run directory '" + run.string() + "'"));
}
