// `cdm train`: train a registered algorithm into a run directory.

#include <filesystem>
#include <fstream>
#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "experiments/algorithms.h"
#include "experiments/commands/commands.h"
#include "experiments/presets.h"
#include "experiments/process.h"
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

std::string read_summary_preset(const std::string& dir) {
  std::ifstream in(std::filesystem::path(dir) / "summary.json");
  if (!in) return "";
  try {
    const auto j = nlohmann::json::parse(in);
    return j.contains("preset") && j["preset"].is_string() ? j["preset"].get<std::string>() : "";
  } catch (const nlohmann::json::exception&) {
    return "";
  }
}

// With --resume the run's own config holds: flags that would change it are refused, naming what
// each would change.
void check_resume_flags(const TrainArgs& a, const std::string& dir) {
  // The preset the run was started with (summary.json; unknown before its first checkpoint).
  const std::string stored_preset = read_summary_preset(dir);
  if (!a.preset.empty() && !stored_preset.empty() && a.preset != stored_preset) {
    throw ConfigError(fmt::format("--preset {} with --resume: the run in '{}' was started with preset {} and keeps "
                                  "it; start a new run with another --out instead",
                                  a.preset, dir, stored_preset));
  }
  auto stored = load_run_config(dir);
  auto changed = load_run_config(dir);
  if (!a.algo.empty() && a.algo != stored.algo) {
    throw ConfigError(fmt::format("--algo {} with --resume: the run in '{}' trains {}; start a new run with another "
                                  "--out instead",
                                  a.algo, dir, stored.algo));
  }
  if (!a.env.empty()) changed.env.name = a.env;
  if (!a.config_file.empty()) config::load_file(changed, a.config_file);
  for (const auto& s : a.sets) config::apply_override(changed, s);
  if (a.seed >= 0) changed.seed = a.seed;
  if (!a.device.empty()) changed.device = a.device;
  if (a.threads > 0) changed.threads = a.threads;
  changed.steps = stored.steps;  // --steps is checked by the run: more extends it
  const auto before = config::values(stored);
  const auto after = config::values(changed);
  std::string diffs;
  for (size_t i = 0; i < before.size() && i < after.size(); ++i) {
    if (before[i].second == after[i].second) continue;
    diffs += fmt::format("{}{}: {} -> {}", diffs.empty() ? "" : ", ", before[i].first, before[i].second,
                         after[i].second);
  }
  if (!diffs.empty()) {
    throw ConfigError(fmt::format("--resume continues the run in '{}' with its own config; the flags given would "
                                  "change it ({}); start a new run with another --out instead",
                                  dir, diffs));
  }
}

int run_train(const TrainArgs& a, std::ostream& out) {
  std::string dir = a.out;
  auto cfg = make_run_config("cdm");
  if (a.resume && dir.empty()) throw ConfigError("--resume needs --out DIR, the run directory to continue");
  // A directory without config.yaml holds no run yet (none was started, or its process was killed
  // before writing it): with --resume and the run's flags it starts as `train` would, so that a
  // preemptible job can run the same command at every start.
  const bool started = a.resume && std::filesystem::exists(std::filesystem::path(dir) / "config.yaml");
  if (!started) {
    if (a.env.empty()) {
      throw ConfigError(a.resume ? fmt::format("--resume: '{}' holds no run yet (no config.yaml); give the run's "
                                               "flags (--env at least) to start it",
                                               dir)
                                 : std::string("--env is required (see `cdm envs`)"));
    }
    cfg = resolve_config({a.algo, a.env, a.preset, a.config_file, a.sets});
    if (a.steps > 0) cfg.steps = a.steps;
    if (a.seed >= 0) cfg.seed = a.seed;
    if (!a.device.empty()) cfg.device = a.device;
    if (a.threads > 0) cfg.threads = a.threads;
    config::validate_all(cfg);
    if (dir.empty()) dir = fmt::format("runs/{}-{}-s{}", cfg.env.name, cfg.algo, cfg.seed);
  } else {
    check_resume_flags(a, dir);
    cfg.steps = a.steps;
  }
  RunOptions opts;
  opts.out_dir = dir;
  opts.resume = started;
  opts.preset = a.preset;
  stop_with_parent_if_asked();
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
  cmd->add_flag("--resume", args->resume,
                "Continue the run in --out from its latest checkpoint (a directory holding no run yet: start it "
                "from the flags)");
  cmd->callback([args, &action] { action = [args](std::ostream& out) { return run_train(*args, out); }; });
}

}  // namespace cdm::experiments
