// `cdm train`: train a registered algorithm into a run directory.

#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cdm/core/error.h"
#include "experiments/algorithms.h"
#include "experiments/commands/commands.h"
#include "experiments/presets.h"
#include "experiments/run.h"

namespace cdm::experiments {
namespace {

struct TrainArgs {
  std::string env;
  std::string algo;
  std::string preset;
  std::string config_file;
  std::vector<std::string> sets;
  int64_t steps = 0;
  int64_t seed = -1;
  std::string device;
  int threads = 0;
  std::string out;
  bool resume = false;
};

int run_train(const TrainArgs& a, std::ostream& out) {
  std::string dir = a.out;
  auto cfg = make_run_config("cdm");
  if (!a.resume) {
    if (a.env.empty()) throw ConfigError("--env is required (see `cdm envs`)");
    cfg = resolve_config({a.algo, a.env, a.preset, a.config_file, a.sets});
    if (a.steps > 0) cfg.steps = a.steps;
    if (a.seed >= 0) cfg.seed = a.seed;
    if (!a.device.empty()) cfg.device = a.device;
    if (a.threads > 0) cfg.threads = a.threads;
    config::validate_all(cfg);
    if (dir.empty()) dir = fmt::format("runs/{}-{}-s{}", cfg.env.name, cfg.algo, cfg.seed);
  } else {
    if (dir.empty()) throw ConfigError("--resume needs --out DIR, the run directory to continue");
    cfg.steps = a.steps;
  }
  RunOptions opts;
  opts.out_dir = dir;
  opts.resume = a.resume;
  const auto s = train_run(cfg, opts);
  out << fmt::format("final evaluation: {:.2f} ± {:.2f} (best {:.2f}) after {} env steps, {:.1f} s\n", s.final_return,
                     s.final_return_std, s.best_return, s.env_steps, s.wall_s);
  out << "run directory: " << dir << '\n';
  return 0;
}

}  // namespace

void add_train_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<TrainArgs>();
  auto* cmd = app.add_subcommand("train", "Train an algorithm (CDM, SAC, ...) on an environment into a run directory");
  cmd->add_option("--env", args->env, "Environment name (see `cdm envs`)");
  cmd->add_option("--algo", args->algo, "Algorithm (see `cdm algos`; default cdm)");
  cmd->add_option("--preset", args->preset, "Preset of experiments/configs/<algo>: efficient (default) or paper");
  cmd->add_option("--config", args->config_file, "YAML config file applied after the preset");
  cmd->add_option("--set", args->sets, "Config override key=value, e.g. --set eval.episodes=5 (repeatable)");
  cmd->add_option("--steps", args->steps, "Env steps of the run (with --resume: extend to this many)")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--seed", args->seed, "Seed of every random source")->check(CLI::Range(int64_t{0}, int64_t{1} << 62));
  cmd->add_option("--device", args->device, "auto | cpu | cuda[:N]");
  cmd->add_option("--threads", args->threads, "LibTorch intra-op threads")->check(CLI::Range(1, 256));
  cmd->add_option("--out", args->out, "Run directory (default runs/<env>-<algo>-s<seed>)");
  cmd->add_flag("--resume", args->resume, "Continue the run in --out from its latest checkpoint");
  cmd->callback([args, &action] { action = [args](std::ostream& out) { return run_train(*args, out); }; });
}

}  // namespace cdm::experiments
