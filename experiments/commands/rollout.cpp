// `cdm rollout`: apply a fixed action sequence (or seeded random actions) to an
// environment and print the trajectory as CSV.

#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "envs/mujoco_env.h"
#include "envs/registry.h"
#include "experiments/commands/commands.h"
#include "experiments/csv.h"

namespace cdm::experiments {
namespace {

struct RolloutArgs {
  std::string env;
  std::string actions;
  int random_steps = 0;
  std::string init_state;
  double reset_noise = -1;
  uint64_t seed = 0;
  std::vector<std::string> sets;
};

// The config a rollout reads: the `env` section only.
struct RolloutConfig : config::Section {
  envs::EnvOptions env;
  void visit(config::Visitor& v) override { v.section("env", env, "environment options"); }
};

int run_rollout(const RolloutArgs& a, std::ostream& out) {
  RolloutConfig cfg;
  cfg.env.name = a.env;
  for (const auto& s : a.sets) config::apply_override(cfg, s);
  if (a.reset_noise >= 0) cfg.env.reset_noise = a.reset_noise;
  config::validate_all(cfg);
  const envs::EnvOptions& opts = cfg.env;
  auto env = envs::make_env(opts);
  const auto& spec = env->spec();

  std::vector<std::vector<double>> actions;
  if (!a.actions.empty()) {
    actions = read_numeric_csv_file(a.actions, static_cast<size_t>(spec.act_dim));
  } else {
    Rng rng(derive_seed(a.seed, 7));
    actions.resize(static_cast<size_t>(a.random_steps));
    for (auto& row : actions) {
      row.resize(static_cast<size_t>(spec.act_dim));
      for (int j = 0; j < spec.act_dim; ++j) row[j] = rng.uniform(spec.act_low[j], spec.act_high[j]);
    }
  }

  env->reset(a.seed);
  if (!a.init_state.empty()) {
    const auto s = parse_number_list(a.init_state, "--init-state");
    if (s.size() != static_cast<size_t>(spec.state_dim)) {
      std::string layout = spec.state_dim == 2 ? "theta, theta_dot" : "the full state";
      if (const auto* mj = envs::find_mujoco_env(*env)) {
        layout = fmt::format("qpos ({} values) then qvel ({} values)", mj->model()->nq, mj->model()->nv);
      }
      throw InputError(fmt::format("--init-state: {} values given, {} needs {} ({})", s.size(), spec.name,
                                   spec.state_dim, layout));
    }
    env->set_state(s);
  }

  std::string header = "t,reward,terminated,truncated";
  for (int i = 0; i < spec.state_dim; ++i) header += fmt::format(",s{}", i);
  out << header << '\n';
  std::vector<double> obs(static_cast<size_t>(spec.obs_dim));
  for (size_t t = 0; t < actions.size(); ++t) {
    const auto info = env->step_into(actions[t].data(), obs.data());
    const auto st = env->state();
    std::string row = fmt::format("{},{},{},{}", t, info.reward, info.terminated ? 1 : 0, info.truncated ? 1 : 0);
    for (double v : st) row += fmt::format(",{}", v);
    out << row << '\n';
    if (info.terminated || info.truncated) break;
  }
  return 0;
}

}  // namespace

void add_rollout_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<RolloutArgs>();
  auto* cmd = app.add_subcommand(
      "rollout",
      "Step an environment through an action sequence and print CSV: t,reward,terminated,truncated,s0,s1,... "
      "(s* = full physical state after the step); stops after a terminating or truncating step");
  cmd->add_option("--env", args->env, "Environment name (see `cdm envs`)")->required();
  auto* acts = cmd->add_option("--actions", args->actions,
                               "CSV file with one action row per step (native units; optional header line)");
  auto* rnd = cmd->add_option("--random", args->random_steps,
                              "Instead of --actions: this many uniform random actions drawn from --seed")
                  ->check(CLI::Range(1, 100000000));
  acts->excludes(rnd);
  cmd->add_option("--init-state", args->init_state,
                  "Full physical state to start from, comma-separated: (theta, theta_dot) for pendulum, "
                  "(x, x_dot, theta, theta_dot) for cartpole_continuous, qpos then qvel for MuJoCo tasks");
  cmd->add_option("--reset-noise", args->reset_noise,
                  "Scale of the reset distribution (1 = default, 0 = nominal start state)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--seed", args->seed, "Seed of the reset (and of --random actions)");
  cmd->add_option("--set", args->sets, "Environment option override, e.g. --set env.max_episode_steps=50 or env.version=5");
  cmd->callback([args, &action, acts, rnd]() {
    if (acts->count() == 0 && rnd->count() == 0) throw CLI::ValidationError("rollout", "give --actions FILE or --random N");
    action = [args](std::ostream& out) { return run_rollout(*args, out); };
  });
}

}  // namespace cdm::experiments
