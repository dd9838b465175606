// `cdm eval`: evaluate the latest checkpoint of a run directory.

#include <optional>
#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cdm/core/device.h"
#include "cdm/core/error.h"
#include "experiments/algorithms.h"
#include "experiments/commands/commands.h"
#include "experiments/evaluation_record.h"
#include "experiments/run.h"

namespace cdm::experiments {
namespace {

struct EvalArgs {
  std::string run;
  int episodes = 10;
  std::optional<uint64_t> seed;  // default: the run's evaluation seed
  std::string device;
  std::vector<std::string> sets;
  double obs_noise = 0.0;
  double model_noise = 0.0;
  bool record = false;
};

int run_eval(const EvalArgs& a, std::ostream& out) {
  auto cfg = load_run_config(a.run);
  if (!a.device.empty()) cfg.device = a.device;
  for (const auto& s : a.sets) config::apply_override(cfg, s);
  config::validate_all(cfg);
  set_threads(cfg.threads);
  const auto device = parse_device(cfg.device);
  auto agent = make_algorithm(cfg.algo, cfg, device);
  agents::load_checkpoint(*agent, checkpoint_path(a.run));
  if (a.model_noise > 0) {
    bool has_policy = true;
    try {
      agent->closed_loop_view();
    } catch (const Error&) {
      has_policy = false;
    }
    if (has_policy) {
      throw ConfigError(fmt::format(
          "--model-noise: {}'s policy acts without its model, so model noise cannot change its evaluation; it acts "
          "in training: cdm train --algo {} --set model.noise={}",
          cfg.algo, cfg.algo, a.model_noise));
    }
    config::apply_override(cfg, fmt::format("model.noise={}", a.model_noise));
  }
  if (a.obs_noise > 0) {
    // σ as a fraction of each observation dimension's standard deviation in the replay buffer.
    const auto std = agent->closed_loop_view().states.to(torch::kDouble).std(0);
    cfg.env.observation_noise.clear();
    for (int64_t i = 0; i < std.size(0); ++i) cfg.env.observation_noise.push_back(a.obs_noise * std[i].item<double>());
  }
  if (a.model_noise > 0 || a.obs_noise > 0) {
    config::validate_all(cfg);
    agent = make_algorithm(cfg.algo, cfg, device);
    agents::load_checkpoint(*agent, checkpoint_path(a.run));
  }
  const uint64_t seed = a.seed ? *a.seed : evaluation_seed(cfg.seed);
  const auto r = agent->evaluate(a.episodes, seed);
  std::string noise;
  if (a.obs_noise > 0) noise += fmt::format(", observation noise {} std", a.obs_noise);
  if (a.model_noise > 0) noise += fmt::format(", model noise {} std", a.model_noise);
  out << fmt::format("{} {} iteration {} ({} env steps): return {:.2f} ± {:.2f} over {} episodes{}\n", cfg.algo,
                     cfg.env.name, agent->iteration(), agent->env_steps(), r.mean, r.std, a.episodes, noise);
  if (cfg.env.cost) out << fmt::format("cost {:.2f} per episode\n", r.cost);
  if (a.record) {
    EvaluationRecord rec;
    rec.obs_noise = a.obs_noise;
    rec.model_noise = a.model_noise;
    rec.episodes = a.episodes;
    rec.run_seed = !a.seed || *a.seed == evaluation_seed(cfg.seed);
    rec.seed = seed;
    rec.sets = a.sets;
    rec.env_steps = agent->env_steps();
    rec.mean = r.mean;
    rec.std = r.std;
    rec.cost = r.cost;
    rec.returns = r.returns;
    record_evaluation(a.run, rec);
    out << fmt::format("recorded in {}/{} ({})\n", a.run, kEvaluationsFile, rec.condition());
  }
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
  cmd->add_option("--obs-noise", args->obs_noise,
                  "Gaussian noise on every observation, as a fraction of each dimension's std in the replay buffer")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--model-noise", args->model_noise,
                  "Gaussian noise on the model's predictions (model.noise) where the policy acts through its model "
                  "(pets); for the others model noise is a training setting")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_flag("--record", args->record,
               "Keep the result in DIR/evaluations.json (one entry per condition; cdm report compares them by seed)");
  cmd->add_option("--set", args->sets,
                  "key=value override of the run's config for this evaluation (e.g. env.cost=true); the "
                  "network sizes must stay those of the checkpoint");
  cmd->callback([args, &action] { action = [args](std::ostream& out) { return run_eval(*args, out); }; });
}

}  // namespace cdm::experiments
