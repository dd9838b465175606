// The kill trial: `cdm train` processes killed with SIGKILL at random moments (start-up, collection,
// model training, checkpoint writing) and resumed with `--resume` end with the metrics and final
// evaluation of the same run left alone; every checkpoint left behind by a kill loads.

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cdm/core/random.h"
#include "experiments/algorithms.h"
#include "experiments/run.h"
#include "tests/support/metrics_rows.h"
#include "tests/support/temp_dir.h"
#include "tests/support/read_file.h"

using namespace cdm;
using cdm::test::read_file;
namespace fs = std::filesystem;

namespace {

const std::string kCdm = std::string(CDM_BINARY_DIR) + "/bin/cdm";

// Starts `cdm args...` with its output appended to `log`; returns the child's PID.
// Everything the child needs is made before fork(): it only calls async-signal-safe functions.
pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(kCdm.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string log_path = log.string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(kCdm.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Waits for `pid`; its exit status (128 + signal when killed).
int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The checkpoint a killed process left, loaded into the run's algorithm (throws if it does not load).
void load_latest(const fs::path& dir) {
  const auto path = experiments::checkpoint_path(dir.string());
  if (!fs::exists(path)) return;
  const auto config = experiments::load_run_config(dir.string());
  auto algorithm = experiments::make_algorithm(config.algo, config, torch::kCPU);
  agents::load_checkpoint(*algorithm, path);
}

struct TrialResult {
  int kills = 0, kills_while_checkpointing = 0, checkpoints_loaded = 0;
};

// Runs `train_args` uninterrupted into DIR/whole, then into DIR/killed, killing the process at
// random moments `kills` times (every third kill the moment a checkpoint is being written) and
// resuming it each time, and compares the two.
TrialResult kill_trial(const fs::path& dir, const std::vector<std::string>& train_args, int kills, uint64_t seed) {
  TrialResult r;
  const auto whole = dir / "whole", killed = dir / "killed";
  auto args = train_args;
  args.insert(args.begin(), "train");
  args.push_back("--out");
  auto whole_args = args, killed_args = args;
  whole_args.push_back(whole.string());
  killed_args.push_back(killed.string());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(wait_for(spawn(whole_args, dir / "whole.log")), 0) << read_file(dir / "whole.log");
  const double whole_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  Rng rng(seed);
  // The command a preemptible job runs at every start: the run's flags with --resume (a fresh
  // start while the directory holds no run, a resume once it does).
  killed_args.push_back("--resume");
  const fs::path tmp_checkpoint = experiments::checkpoint_path(killed.string()) + ".tmp";
  for (int attempt = 0;; ++attempt) {
    const pid_t pid = spawn(killed_args, dir / "killed.log");
    if (r.kills >= kills) {
      const int code = wait_for(pid);
      EXPECT_EQ(code, 0) << read_file(dir / "killed.log");
      break;
    }
    const bool at_checkpoint = r.kills % 3 == 2;
    // Kill moments spread over a quarter of the uninterrupted run's time, at least 0.1–1.6 s.
    const double delay = rng.uniform(0.1, std::max(1.6, whole_s / 4));
    const auto start = std::chrono::steady_clock::now();
    int status = 0;
    bool exited = false;
    for (;;) {
      const pid_t w = ::waitpid(pid, &status, WNOHANG);
      if (w == pid) {
        exited = true;
        break;
      }
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (at_checkpoint ? fs::exists(tmp_checkpoint) || t > 4 * delay : t > delay) break;
      std::this_thread::sleep_for(std::chrono::microseconds(at_checkpoint ? 200 : 2000));
    }
    if (exited) {
      // The run ended before this kill: it must have ended well; start again is not needed.
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_file(dir / "killed.log");
      ADD_FAILURE() << "the run finished after " << r.kills << " kills; the trial needs " << kills;
      break;
    }
    if (at_checkpoint && fs::exists(tmp_checkpoint)) ++r.kills_while_checkpointing;
    ::kill(pid, SIGKILL);
    wait_for(pid);
    ++r.kills;
    try {
      load_latest(killed);
      if (fs::exists(experiments::checkpoint_path(killed.string()))) ++r.checkpoints_loaded;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "after kill " << r.kills << ", the checkpoint does not load: " << e.what();
    }
  }
  EXPECT_EQ(cdm::test::metrics_without_timings(killed / "metrics.csv"),
            cdm::test::metrics_without_timings(whole / "metrics.csv"));
  const auto a = nlohmann::json::parse(read_file(whole / "summary.json"));
  const auto b = nlohmann::json::parse(read_file(killed / "summary.json"));
  EXPECT_EQ(b["status"], "finished");
  EXPECT_EQ(b["final_eval_return"], a["final_eval_return"]);
  EXPECT_EQ(b["env_steps"], a["env_steps"]);
  return r;
}

}  // namespace

TEST(SlowReliability, RunsKilledAtRandomMomentsResumeToTheUninterruptedMetrics) {
  cdm::test::TempDir tmp;
  // CDM on Pendulum: collection, model and metric training, SAC updates, 100-step iterations that
  // end mid-episode, a checkpoint after each.
  fs::create_directories(tmp.path() / "cdm");
  const auto cdm = kill_trial(tmp.path() / "cdm",
                              {"--env", "pendulum", "--algo", "cdm", "--steps", "3000", "--seed", "5", "--set",
                               "schedule.warmup_steps=300", "--set", "schedule.iteration_steps=100", "--set",
                               "schedule.model_updates=20", "--set", "schedule.metric_updates=10", "--set",
                               "schedule.rollout_batch=200", "--set", "eval.episodes=2", "--set",
                               "sac.hidden_width=32", "--set", "model.hidden=32", "--set", "metric.hidden=16"},
                              14, 11);
  // SAC on HalfCheetah: 1,000-step MuJoCo episodes, every checkpoint mid-episode.
  fs::create_directories(tmp.path() / "sac");
  const auto sac = kill_trial(tmp.path() / "sac",
                              {"--env", "half_cheetah", "--algo", "sac", "--steps", "3000", "--seed", "2", "--set",
                               "schedule.warmup_steps=500", "--set", "schedule.iteration_steps=250", "--set",
                               "eval.episodes=1", "--set", "sac.hidden_width=32"},
                              8, 12);
  const int kills = cdm.kills + sac.kills;
  std::cout << "kill trial: " << kills << " kills (" << cdm.kills << " CDM/Pendulum, " << sac.kills
            << " SAC/HalfCheetah), " << cdm.kills_while_checkpointing + sac.kills_while_checkpointing
            << " while a checkpoint was being written, " << cdm.checkpoints_loaded + sac.checkpoints_loaded
            << " checkpoints loaded after a kill\n";
  EXPECT_GE(kills, 20);
}
