// `cdm eval`: evaluate the latest checkpoint of a run directory.

#include <optional>
#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cdm/core/device.h"
#include "experiments/algorithms.h"
#include "experiments/commands/commands.h"
#include "experiments/run.h"

namespace cdm::experiments {
namespace {

struct EvalArgs {
  std::string run;
  int episodes = 10;
  std::optional<uint64_t> seed;  // default: the run's evaluation seed
  std::string device;
  std::vector<std::string> sets;
};

int run_eval(const EvalArgs& a, std::ostream& out) {
  auto cfg = load_run_config(a.run);
  if (!a.device.empty()) cfg.device = a.device;
  for (const auto& s : a.sets) config::apply_override(cfg, s);
  config::validate_all(cfg);
  set_threads(cfg.threads);
  const auto agent = make_algorithm(cfg.algo, cfg, parse_device(cfg.device));
  agents::load_checkpoint(*agent, checkpoint_path(a.run));
  const auto r = agent->evaluate(a.episodes, a.seed ? *a.seed : evaluation_seed(cfg.seed));
  out << fmt::format("{} {} iteration {} ({} env steps): return {:.2f} ± {:.2f} over {} episodes\n", cfg.algo,
                     cfg.env.name, agent->iteration(), agent->env_steps(), r.mean, r.std, a.episodes);
  if (cfg.env.cost) out << fmt::format("cost {:.2f} per episode\n", r.cost);
  return 0;
}

}  // namespace

void add_eval_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand("eval", "Evaluate the deterministic policy of a run's latest checkpoint");
  cmd->add_option("--run", args->run, "Run directory")->required();
  cmd->add_option("--episodes", args->episodes, "Episodes")->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", args->seed, "Seed of the evaluation environment (default: the run's own evaluation seed, "
                  "the start states of its training-loop evaluations)");
  cmd->add_option("--device", args->device, "auto | cpu | cuda[:N]");
  cmd->add_option("--set", args->sets,
                  "key=value override of the run's config for this evaluation (e.g. env.cost=true); the "
                  "network sizes must stay those of the checkpoint");
  cmd->callback([args, &action] { action = [args](std::ostream& out) { return run_eval(*args, out); }; });
}

}  // namespace cdm::experiments
