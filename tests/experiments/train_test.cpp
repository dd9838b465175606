#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cdm/core/atomic_file.h"
#include "cdm/core/config.h"
#include "cdm/core/file_lock.h"
#include "experiments/algorithms.h"
#include "experiments/build_info.h"
#include "experiments/run.h"
#include "experiments/tensorboard.h"
#include "tests/support/error_of.h"
#include "tests/support/metrics_rows.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_config.h"
#include "tests/support/read_file.h"

using namespace cdm;
using cdm::test::read_file;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

std::vector<std::vector<std::string>> read_rows(const fs::path& csv, const std::string& algo = "cdm") {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  const auto config = test::tiny_config("pendulum", algo);
  EXPECT_EQ(line, experiments::metrics_header(*experiments::make_algorithm(algo, config, torch::kCPU)));
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    rows.push_back(f);
  }
  return rows;
}

// Options of a run into `dir` without the progress display.
experiments::RunOptions quiet_options(const fs::path& dir) {
  experiments::RunOptions o;
  o.out_dir = dir.string();
  o.progress = false;
  return o;
}

}  // namespace

TEST(TrainRun, WritesTheRunDirectory) {
  cdm::test::TempDir tmp;
  const auto dir = tmp.path() / "run";
  auto o = quiet_options(dir);
  auto cfg = test::tiny_config();
  cfg.steps = 500;
  const auto s = experiments::train_run(cfg, o);
  EXPECT_EQ(s.env_steps, 500);
  for (const char* f : {"config.yaml", "metrics.csv", "summary.json", "log.txt", "checkpoints/latest.pt"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const auto rows = read_rows(dir / "metrics.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows.back()[0], "5");
  EXPECT_EQ(rows.back()[1], "500");
  const auto j = nlohmann::json::parse(read_file(dir / "summary.json"));
  EXPECT_EQ(j["env_steps"], 500);
  EXPECT_DOUBLE_EQ(j["final_eval_return"].get<double>(), s.final_return);
  EXPECT_TRUE(j.contains("versions"));
  EXPECT_EQ(j["device"], "cpu");
  EXPECT_EQ(j["runtime"]["gemm"], "onednn");  // which products the run's layers used
  // Provenance: the build's commit, whether its tree had local changes, its type, the BLAS kernel.
  const auto build = experiments::build_info();
  EXPECT_EQ(j["build"]["commit"], build.commit);
  EXPECT_FALSE(j["build"]["commit"].get<std::string>().empty());
  EXPECT_EQ(j["build"]["modified"], build.modified);
  EXPECT_EQ(j["build"]["build_type"], build.build_type);
  EXPECT_FALSE(j["runtime"]["blas_kernel"].get<std::string>().empty());
  // The resolved config reloads to the same values.
  const auto back = experiments::load_run_config(dir.string());
  EXPECT_EQ(back.settings<agents::CdmSettings>().schedule.iteration_steps, 100);
  EXPECT_EQ(back.settings<agents::CdmSettings>().model.hidden, 32);
  // A second run into the same directory is refused.
  EXPECT_THROW(experiments::train_run(cfg, o), InputError);
}

TEST(TrainRun, ResumeContinuesMetricsWithoutDuplicates) {
  cdm::test::TempDir tmp;
  const auto dir = tmp.path() / "run";
  auto o = quiet_options(dir);
  auto cfg = test::tiny_config();
  cfg.steps = 400;
  experiments::train_run(cfg, o);
  // A row logged after the last checkpoint (a process killed before it saved) is dropped on resume.
  {
    std::ofstream m(dir / "metrics.csv", std::ios::app);
    m << "5,500,1.0,-1,0,,,,,,,,,,,\n";
  }
  o.resume = true;
  auto more = experiments::make_run_config("cdm");
  more.steps = 700;
  const auto s = experiments::train_run(more, o);
  EXPECT_EQ(s.env_steps, 700);
  const auto rows = read_rows(dir / "metrics.csv");
  ASSERT_EQ(rows.size(), 7u);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][0], std::to_string(i + 1));
    EXPECT_EQ(rows[i][1], std::to_string(100 * (i + 1)));
  }
  EXPECT_GE(std::stod(rows[4][2]), std::stod(rows[3][2]));
}

TEST(Cli, TrainAndEval) {
  cdm::test::TempDir tmp;
  const auto dir = (tmp.path() / "run").string();
  const auto r = cdm::test::run_cli({"train", "--env", "pendulum", "--steps", "400", "--seed", "3", "--out", dir, "--set",
                          "schedule.warmup_steps=300", "--set", "schedule.iteration_steps=200", "--set",
                          "schedule.updates_per_step=1", "--set", "schedule.model_updates=3", "--set",
                          "schedule.metric_updates=3", "--set", "schedule.rollout_batch=50", "--set",
                          "eval.every=1", "--set", "eval.episodes=1", "--set", "sac.hidden_width=16",
                          "--set", "model.hidden=16", "--set", "metric.hidden=8"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("final evaluation"));
  EXPECT_THAT(r.out, HasSubstr(dir));
  const auto e = cdm::test::run_cli({"eval", "--run", dir, "--episodes", "2"});
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("400 env steps"));
  EXPECT_THAT(e.out, HasSubstr("over 2 episodes"));
  EXPECT_THAT(e.out, ::testing::Not(HasSubstr("cost")));
  // The saved policy under the environment's constraint, and a bad override.
  const auto c = cdm::test::run_cli({"eval", "--run", dir, "--episodes", "2", "--set", "env.cost=true"});
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_THAT(c.out, HasSubstr("cost "));
  EXPECT_THAT(c.out, HasSubstr("per episode"));
  const auto bad = cdm::test::run_cli({"eval", "--run", dir, "--set", "env.cost_threshold=-1"});
  EXPECT_NE(bad.code, 0);
  EXPECT_THAT(bad.err, HasSubstr("env.cost_threshold"));
}

TEST(Cli, TrainRejectsBadConfig) {
  cdm::test::TempDir tmp;
  const auto dir = (tmp.path() / "run").string();
  auto r = cdm::test::run_cli({"train", "--env", "pendulum", "--out", dir, "--set", "schedule.nosuch=1"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("unknown config key 'schedule.nosuch'"));
  EXPECT_THAT(r.err, HasSubstr("warmup_steps"));
  r = cdm::test::run_cli({"train", "--env", "pendulum", "--out", dir, "--set", "contraction.alpha=1.5"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("contraction.alpha"));
  EXPECT_THAT(r.err, HasSubstr("(0, 1)"));
  r = cdm::test::run_cli({"train", "--env", "pendulum", "--out", dir, "--preset", "fast"});
  EXPECT_THAT(r.err, HasSubstr("unknown preset 'fast'"));
  r = cdm::test::run_cli({"eval", "--run", (tmp.path() / "none").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("not a run directory"));
  // A setting the algorithm refuses when it is made: no run directory is left behind.
  r = cdm::test::run_cli({"train", "--env", "pendulum", "--algo", "cpo", "--out", dir, "--set", "env.cost=false"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("env.cost"));
  r = cdm::test::run_cli({"train", "--env", "pendulum", "--out", dir, "--set", "env.cost_threshold=-2"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("env.cost_threshold"));
  EXPECT_FALSE(fs::exists(dir));
}

TEST(TrainRun, ResumeRejectsAMalformedMetricsFile) {
  cdm::test::TempDir tmp;
  const auto dir = tmp.path() / "run";
  auto o = quiet_options(dir);
  auto cfg = test::tiny_config();
  cfg.steps = 300;
  experiments::train_run(cfg, o);
  const auto before = read_file(dir / "metrics.csv");
  {
    std::ofstream m(dir / "metrics.csv", std::ios::app);
    m << "2,200,abc,xyz\n";
  }
  o.resume = true;
  auto more = experiments::make_run_config("cdm");
  more.steps = 400;
  try {
    experiments::train_run(more, o);
    FAIL() << "resume accepted a malformed metrics row";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("malformed row"));
  }
  // The checkpoint is untouched and still loads.
  const auto config = experiments::load_run_config(dir.string());
  const auto agent = experiments::make_algorithm(config.algo, config, torch::kCPU);
  agents::load_checkpoint(*agent, experiments::checkpoint_path(dir.string()));
  EXPECT_EQ(agent->env_steps(), 300);
  EXPECT_THAT(read_file(dir / "metrics.csv"), HasSubstr(before));
}

TEST(Cli, AlgorithmsAreChosenByNameAndOwnTheirSettings) {
  const auto algos = cdm::test::run_cli({"algos"});
  ASSERT_EQ(algos.code, 0) << algos.err;
  EXPECT_THAT(algos.out, HasSubstr("cdm "));
  EXPECT_THAT(algos.out, HasSubstr("sac "));
  // Only what applies: SAC has no model, metric or contraction sections.
  const auto sac = cdm::test::run_cli({"config", "--algo", "sac"});
  ASSERT_EQ(sac.code, 0) << sac.err;
  EXPECT_THAT(sac.out, HasSubstr("algo: \"sac\""));
  EXPECT_THAT(sac.out, HasSubstr("sac:"));
  EXPECT_THAT(sac.out, ::testing::Not(HasSubstr("model:")));
  EXPECT_THAT(sac.out, ::testing::Not(HasSubstr("contraction:")));
  const auto cdm_paper = cdm::test::run_cli({"config", "--algo", "cdm", "--preset", "paper"});
  ASSERT_EQ(cdm_paper.code, 0) << cdm_paper.err;
  EXPECT_THAT(cdm_paper.out, HasSubstr("warmup_steps: 5000"));
  EXPECT_THAT(cdm_paper.out, HasSubstr("model:"));
  // The algorithm may also come from --set or the config file.
  const auto by_set = cdm::test::run_cli({"config", "--set", "algo=sac"});
  ASSERT_EQ(by_set.code, 0) << by_set.err;
  EXPECT_THAT(by_set.out, ::testing::Not(HasSubstr("model:")));

  cdm::test::TempDir tmp;
  const auto file = (tmp.path() / "sac.yaml").string();
  { std::ofstream(file) << "algo: sac\nsac:\n  tau: 0.02\n"; }
  const auto by_file = cdm::test::run_cli({"config", "--config", file});
  ASSERT_EQ(by_file.code, 0) << by_file.err;
  EXPECT_THAT(by_file.out, HasSubstr("tau: 0.02"));
  EXPECT_THAT(by_file.out, ::testing::Not(HasSubstr("model:")));

  const auto dir = (tmp.path() / "run").string();
  auto r = cdm::test::run_cli({"train", "--env", "pendulum", "--algo", "nosuch", "--out", dir});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("unknown algorithm 'nosuch'; known algorithms: cdm, sac"));
  r = cdm::test::run_cli({"train", "--env", "pendulum", "--algo", "sac", "--out", dir, "--set", "model.members=3"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("unknown config key 'model'"));
  r = cdm::test::run_cli({"config", "--set", "displacement.displacement=jvp"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("'displacement.displacement' was renamed: use 'displacement.method'"));
  r = cdm::test::run_cli({"config", "--set", "schedule.eval_episodes=3"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("use 'eval.episodes'"));
  r = cdm::test::run_cli({"config", "--algo", "sac", "--preset", "fast"});
  EXPECT_THAT(r.err, HasSubstr("unknown preset 'fast' for algorithm 'sac'; valid presets: cdm_schedule, efficient, paper"));
  EXPECT_FALSE(fs::exists(dir + "/config.yaml"));
}

TEST(TrainRun, SacRunDirectoryHasItsOwnColumnsAndResumes) {
  cdm::test::TempDir tmp;
  const auto dir = tmp.path() / "run";
  auto o = quiet_options(dir);
  auto cfg = test::tiny_config("pendulum", "sac");
  cfg.steps = 400;
  experiments::train_run(cfg, o);
  const auto rows = read_rows(dir / "metrics.csv", "sac");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(experiments::load_run_config(dir.string()).algo, "sac");
  o.resume = true;
  auto more = experiments::make_run_config("sac");
  more.steps = 500;
  EXPECT_EQ(experiments::train_run(more, o).env_steps, 500);
  EXPECT_EQ(read_rows(dir / "metrics.csv", "sac").size(), 5u);
}

TEST(TrainRun, WithTheEnvironmentsCostEveryAlgorithmReportsEvalCost) {
  cdm::test::TempDir tmp;
  for (const char* algo : {"sac", "ppo", "cpo"}) {
    SCOPED_TRACE(algo);
    const auto dir = tmp.path() / algo;
    auto o = quiet_options(dir);
    auto cfg = test::tiny_config("pendulum", algo);
    cfg.env.cost = true;
    cfg.steps = 400;
    experiments::train_run(cfg, o);
    std::ifstream in(dir / "metrics.csv");
    std::string header, row;
    std::getline(in, header);
    EXPECT_THAT(header, HasSubstr("train_return,eval_cost"));
    std::getline(in, row);
    // The untrained Pendulum policy: a cost between 0 and the episode length.
    std::stringstream ss(row);
    std::vector<std::string> f;
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_GE(f.size(), 7u);
    const double cost = std::stod(f[6]);
    EXPECT_GE(cost, 0.0);
    EXPECT_LE(cost, 200.0);
    const auto summary = nlohmann::json::parse(read_file(dir / "summary.json"));
    ASSERT_TRUE(summary.contains("final_eval_cost"));
    EXPECT_GE(summary["final_eval_cost"].get<double>(), 0.0);
  }
  // Without it: no column.
  const auto dir = tmp.path() / "plain";
  auto o = quiet_options(dir);
  auto cfg = test::tiny_config("pendulum", "sac");
  cfg.steps = 200;
  experiments::train_run(cfg, o);
  std::ifstream in(dir / "metrics.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_THAT(header, ::testing::Not(HasSubstr("eval_cost")));
}

namespace {

// A tiny CDM run of `steps` env steps trained into `dir` through the command line.
cdm::test::CliResult train_tiny(const std::string& dir, int steps, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"train", "--env", "pendulum", "--steps", std::to_string(steps), "--seed", "3",
                                "--out", dir, "--set", "schedule.warmup_steps=200", "--set",
                                "schedule.iteration_steps=100", "--set", "schedule.model_updates=3", "--set",
                                "schedule.metric_updates=3", "--set", "schedule.rollout_batch=50", "--set",
                                "eval.episodes=1", "--set", "sac.hidden_width=16", "--set", "sac.batch_size=32",
                                "--set", "schedule.batch_size=32", "--set", "model.hidden=16", "--set",
                                "metric.hidden=8"};
  args.insert(args.end(), extra.begin(), extra.end());
  return cdm::test::run_cli(args);
}

}  // namespace

TEST(TrainRun, ASecondWriterIsRefusedWithTheHoldersPid) {
  cdm::test::TempDir tmp;
  const auto dir = tmp.path() / "run";
  fs::create_directories(dir);
  const std::string config_text = "algo: cdm\nsteps: 123\n";
  write_text_atomic((dir / "config.yaml").string(), config_text);
  FileLock held((dir / "lock").string());  // as a `cdm train` of this directory in another process holds it
  auto o = quiet_options(dir);
  const auto message = test::error_of([&] { experiments::train_run(test::tiny_config(), o); });
  EXPECT_THAT(message, HasSubstr("is in use by process " + std::to_string(::getpid())));
  o.resume = true;
  auto request = experiments::make_run_config("cdm");
  request.steps = 0;
  EXPECT_THAT(test::error_of([&] { experiments::train_run(request, o); }), HasSubstr("is in use by process"));
  EXPECT_EQ(read_file(dir / "config.yaml"), config_text);  // nothing of the holder's run was touched
  EXPECT_FALSE(fs::exists(dir / "metrics.csv"));
}

TEST(TrainRun, ADirectoryWithoutACheckpointStartsAfresh) {
  // What a start killed before its first checkpoint leaves: a config, a log, a metrics row, no checkpoint.
  for (const bool resume : {false, true}) {
    cdm::test::TempDir tmp;
    const auto dir = tmp.path() / "run";
    auto cfg = test::tiny_config();
    cfg.steps = 400;
    fs::create_directories(dir / "checkpoints");
    write_text_atomic((dir / "config.yaml").string(), config::to_yaml(cfg));
    write_text_atomic((dir / "log.txt").string(), "");
    write_text_atomic((dir / "metrics.csv").string(), "stale,row\n");
    auto o = quiet_options(dir);
    o.resume = resume;
    auto request = resume ? experiments::make_run_config("cdm") : cfg;
    if (resume) request.steps = 0;
    const auto s = experiments::train_run(request, o);
    EXPECT_EQ(s.env_steps, 400) << "resume " << resume;
    EXPECT_EQ(read_rows(dir / "metrics.csv").size(), 4u) << "resume " << resume;
    EXPECT_TRUE(fs::exists(dir / "checkpoints" / "latest.pt"));
  }
}

TEST(Cli, ResumeRefusesFlagsThatWouldChangeTheRun) {
  cdm::test::TempDir tmp;
  const auto dir = (tmp.path() / "run").string();
  ASSERT_EQ(train_tiny(dir, 300).code, 0);
  const auto config_before = read_file(fs::path(dir) / "config.yaml");
  const auto refused = [&](std::vector<std::string> flags, const std::string& says) {
    std::vector<std::string> args{"train", "--resume", "--out", dir};
    args.insert(args.end(), flags.begin(), flags.end());
    const auto r = cdm::test::run_cli(args);
    EXPECT_EQ(r.code, 1) << flags[0];
    EXPECT_THAT(r.err, HasSubstr(says)) << flags[0];
  };
  refused({"--env", "cartpole_continuous"}, "env.name: pendulum -> cartpole_continuous");
  refused({"--seed", "4"}, "seed: 3 -> 4");
  refused({"--set", "sac.lr=0.5"}, "sac.lr: 0.001 -> 0.5");
  refused({"--algo", "sac"}, "trains cdm");
  refused({"--preset", "paper"}, "--preset paper with --resume: the run in '" + dir + "' was started with preset efficient");
  refused({"--steps", "200"}, "--steps 200 is below the 300 steps");
  const auto yaml = (tmp.path() / "other.yaml").string();
  write_text_atomic(yaml, "eval:\n  episodes: 7\n");
  refused({"--config", yaml}, "eval.episodes: 1 -> 7");
  EXPECT_EQ(read_file(fs::path(dir) / "config.yaml"), config_before);
  // Flags that change nothing are accepted; more steps extend the run.
  const auto same = cdm::test::run_cli(
      {"train", "--resume", "--out", dir, "--env", "pendulum", "--seed", "3", "--preset", "efficient"});
  EXPECT_EQ(same.code, 0) << same.err;
  const auto longer = cdm::test::run_cli({"train", "--resume", "--out", dir, "--steps", "400"});
  ASSERT_EQ(longer.code, 0) << longer.err;
  EXPECT_THAT(longer.out, HasSubstr("after 400 env steps"));
}

TEST(Cli, ADamagedCheckpointIsRefusedNamingTheFile) {
  cdm::test::TempDir tmp;
  const auto dir = (tmp.path() / "run").string();
  ASSERT_EQ(train_tiny(dir, 300).code, 0);
  const auto ckpt = experiments::checkpoint_path(dir);
  std::string bytes = read_file(ckpt);
  ASSERT_GT(bytes.size(), 2000u);
  for (size_t i = 0; i < 400; ++i) bytes[1000 + i] = static_cast<char>(bytes[1000 + i] ^ 0x5a);
  write_text_atomic(ckpt, bytes);
  const auto e = cdm::test::run_cli({"eval", "--run", dir});
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr(ckpt));
  EXPECT_THAT(e.err, HasSubstr("damaged"));
  const auto r = cdm::test::run_cli({"train", "--resume", "--out", dir, "--steps", "400"});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("damaged"));
  // Cut short, too.
  write_text_atomic(ckpt, bytes.substr(0, bytes.size() / 2));
  EXPECT_THAT(cdm::test::run_cli({"eval", "--run", dir}).err, HasSubstr("truncated"));
}

TEST(TrainRun, LogAndSummaryFollowTheRun) {
  cdm::test::TempDir tmp;
  const auto dir = (tmp.path() / "run").string();
  const auto r = train_tiny(dir, 300);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto log = read_file(fs::path(dir) / "log.txt");
  EXPECT_THAT(log, HasSubstr("iteration 1: 100 of 300 env steps, eval"));
  EXPECT_THAT(log, HasSubstr("iteration 3: 300 of 300 env steps"));
  EXPECT_THAT(log, HasSubstr("final evaluation:"));
  const auto j = nlohmann::json::parse(read_file(fs::path(dir) / "summary.json"));
  EXPECT_EQ(j["status"], "finished");
  EXPECT_EQ(j["preset"], "efficient");
  EXPECT_EQ(j["steps"], 300);
  EXPECT_TRUE(j["started"].is_string());
  EXPECT_TRUE(j["ended"].is_string());
  // A run that fails records the error in its log and its summary.
  write_text_atomic((fs::path(dir) / "metrics.csv").string(), "not,the,header\n");
  const auto g = cdm::test::run_cli({"train", "--resume", "--out", dir, "--steps", "500"});
  EXPECT_EQ(g.code, 1);
  EXPECT_THAT(read_file(fs::path(dir) / "log.txt"), HasSubstr("error: '" + dir + "/metrics.csv' is not the metrics file"));
  const auto failed = nlohmann::json::parse(read_file(fs::path(dir) / "summary.json"));
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_THAT(failed["error"].get<std::string>(), HasSubstr("is not the metrics file"));
}

// Trains `cfg` into `o.out_dir`, asking the run to stop as `signal` would once its first evaluation
// row is written (as Ctrl-C or a cluster's preemption); the InterruptedError's message, or "" when
// the run ended first.
std::string train_until_stopped(const agents::RunConfig& cfg, experiments::RunOptions o, int signal) {
  // The stop is requested when the first metrics row is written, so that even a run that ends in a
  // fraction of a second is stopped at the same point every time.
  o.on_evaluation = [signal](int64_t, int64_t) { experiments::request_stop(signal); };
  try {
    experiments::train_run(cfg, o);
  } catch (const experiments::InterruptedError& e) {
    return e.what();
  }
  return "";
}

TEST(TrainRun, AStopSignalWritesACheckpointAndTheRunResumes) {
  cdm::test::TempDir tmp;
  const auto dir = tmp.path() / "run";
  auto o = quiet_options(dir);
  auto cfg = test::tiny_config();
  cfg.steps = 3000;
  cfg.eval.checkpoint_every = 100;  // no checkpoint but the one the signal asks for
  const std::string message = train_until_stopped(cfg, o, SIGINT);
  EXPECT_THAT(message, HasSubstr("interrupted by SIGINT"));
  EXPECT_THAT(message, HasSubstr("cdm train --resume --out " + dir.string()));
  ASSERT_TRUE(fs::exists(dir / "checkpoints" / "latest.pt"));
  const auto j = nlohmann::json::parse(read_file(dir / "summary.json"));
  EXPECT_EQ(j["status"], "interrupted");
  const int64_t stopped_at = j["env_steps"].get<int64_t>();
  EXPECT_LT(stopped_at, 3000);
  EXPECT_EQ(read_rows(dir / "metrics.csv").size(), static_cast<size_t>(stopped_at / 100));
  EXPECT_THAT(read_file(dir / "log.txt"), HasSubstr("interrupted by SIGINT"));
  // The interrupted run continues from its checkpoint to the end.
  o.resume = true;
  auto request = experiments::make_run_config("cdm");
  request.steps = 0;
  const auto s = experiments::train_run(request, o);
  EXPECT_EQ(s.env_steps, 3000);
  EXPECT_EQ(read_rows(dir / "metrics.csv").size(), 30u);
  EXPECT_EQ(nlohmann::json::parse(read_file(dir / "summary.json"))["status"], "finished");
}

namespace {

// The scalars of a run's event files by env step, as their bits (NaN equals NaN), wall-clock tags
// aside; a step written twice is a failure (TensorBoard would draw it twice).
std::map<int64_t, std::vector<std::pair<std::string, uint32_t>>> tensorboard_rows(const fs::path& tb) {
  std::map<int64_t, std::vector<std::pair<std::string, uint32_t>>> rows;
  for (const auto& e : experiments::read_event_dir(tb)) {
    if (e.scalars.empty()) continue;
    EXPECT_EQ(rows.count(e.step), 0u) << "step " << e.step << " written twice in " << tb;
    auto& row = rows[e.step];
    for (const auto& [tag, v] : e.scalars) {
      uint32_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      if (tag.rfind("time/", 0) != 0) row.emplace_back(tag, bits);
    }
  }
  return rows;
}

}  // namespace

// Outside the anonymous namespace: the test classes GoogleTest derives from a fixture have external
// linkage, and a fixture of internal linkage draws -Wsubobject-linkage where the file is compiled
// inside a unity batch.
struct ResumeCase {
  std::string algo, env;
};

class ExactResume : public ::testing::TestWithParam<ResumeCase> {};

TEST_P(ExactResume, AStoppedAndResumedRunEqualsTheUninterruptedOne) {
  const auto& p = GetParam();
  cdm::test::TempDir tmp;
  auto cfg = test::tiny_config(p.env, p.algo);
  cfg.steps = 500;  // iterations of 100 steps end mid-episode
  const auto whole = experiments::train_run(cfg, quiet_options(tmp.path() / "whole"));

  const auto dir = tmp.path() / "stopped";
  const bool interrupted = !train_until_stopped(cfg, quiet_options(dir), SIGTERM).empty();
  ASSERT_TRUE(interrupted) << "the run ended before the stop request";
  auto o = quiet_options(dir);
  o.resume = true;
  auto request = experiments::make_run_config(p.algo);
  request.steps = 0;
  const auto resumed = experiments::train_run(request, o);
  EXPECT_EQ(cdm::test::metrics_without_timings(dir / "metrics.csv"),
            cdm::test::metrics_without_timings(tmp.path() / "whole" / "metrics.csv"));
  EXPECT_EQ(resumed.final_return, whole.final_return);
  EXPECT_EQ(resumed.env_steps, whole.env_steps);
  // Its TensorBoard files (one per process) hold every evaluation once, with the uninterrupted
  // run's values.
  const auto tb = tensorboard_rows(dir / "tb");
  EXPECT_EQ(tb, tensorboard_rows(tmp.path() / "whole" / "tb"));
  EXPECT_EQ(tb.size() + 1, cdm::test::metrics_without_timings(dir / "metrics.csv").size());  // + its header
  int files = 0;
  for ([[maybe_unused]] const auto& f : fs::directory_iterator(dir / "tb")) ++files;
  EXPECT_EQ(files, 2);
}

INSTANTIATE_TEST_SUITE_P(
    Algorithms, ExactResume,
    ::testing::Values(ResumeCase{"cdm", "pendulum"}, ResumeCase{"sac", "pendulum"}, ResumeCase{"sac", "reacher"},
                      ResumeCase{"sac", "half_cheetah"}, ResumeCase{"td3", "walker2d"}, ResumeCase{"mbpo", "pendulum"},
                      ResumeCase{"pets", "pendulum"}, ResumeCase{"ppo", "cartpole_continuous"},
                      ResumeCase{"cpo", "pendulum"}, ResumeCase{"learned_ccm", "pendulum"}),
    [](const ::testing::TestParamInfo<ResumeCase>& info) { return info.param.algo + "_" + info.param.env; });

TEST(Cli, ResumeOfADirectoryWithoutARunStartsItFromTheFlags) {
  cdm::test::TempDir tmp;
  const auto dir = (tmp.path() / "job").string();
  const auto bare = cdm::test::run_cli({"train", "--resume", "--out", dir});
  EXPECT_EQ(bare.code, 1);
  EXPECT_THAT(bare.err, HasSubstr("holds no run yet (no config.yaml); give the run's flags"));
  // The command a preemptible job runs at every start: the first starts the run, the next ones
  // resume it (here: find it finished).
  const std::vector<std::string> job{"train", "--resume", "--out", dir, "--env", "pendulum", "--steps", "400",
                                     "--seed", "3", "--set", "schedule.warmup_steps=300", "--set",
                                     "schedule.iteration_steps=200", "--set", "schedule.updates_per_step=1", "--set",
                                     "schedule.model_updates=3", "--set", "schedule.metric_updates=3", "--set",
                                     "schedule.rollout_batch=50", "--set", "eval.episodes=1", "--set",
                                     "sac.hidden_width=16", "--set", "model.hidden=16", "--set", "metric.hidden=8"};
  const auto first = cdm::test::run_cli(job);
  ASSERT_EQ(first.code, 0) << first.err;
  const auto again = cdm::test::run_cli(job);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("after 400 env steps"));
  EXPECT_EQ(read_rows(fs::path(dir) / "metrics.csv").size(), 2u);
}
