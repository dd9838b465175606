#include "envs/env.h"

#include <cmath>

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "envs/registry.h"

namespace cdm::envs {

void EnvOptions::visit(config::Visitor& v) {
  v.field("name", name, "registered environment name (see `cdm envs`)", {});
  v.field("max_episode_steps", max_episode_steps, "episode length; 0 keeps the environment's default",
          config::closed(0, 100000000));
  v.field("reset_noise", reset_noise, "scale of the reset distribution's width; 0 starts at the nominal state",
          config::closed(0, 100));
  v.field("version", version, "Gymnasium semantics of the MuJoCo tasks: 4 or 5", config::closed(4, 5));
  v.field("cost", cost,
          "switch on the environment's constraint: a per-step cost of 1 when its quantity exceeds the threshold "
          "(`eval_cost` in metrics.csv)");
  v.field("cost_threshold", cost_threshold, "threshold of the constraint; 0 keeps the environment's own",
          config::at_least(0));
}

void EnvOptions::validate() const {
  if (!is_registered(name)) {
    std::string names;
    for (const auto& n : env_names()) names += (names.empty() ? "" : ", ") + n;
    throw ConfigError(fmt::format("config key 'env.name': unknown environment '{}'; registered: {}", name, names));
  }
  if (cost) make_env(*this);  // a ConfigError naming env.cost when the environment defines no constraint
}

std::vector<double> Env::reset(uint64_t s) {
  seed(s);
  return reset();
}

std::vector<double> Env::reset() {
  std::vector<double> obs(static_cast<size_t>(spec().obs_dim));
  reset_into(obs.data());
  return obs;
}

StepResult Env::step(const std::vector<double>& action) {
  if (action.size() != static_cast<size_t>(spec().act_dim)) {
    throw InputError(fmt::format("{}: action has {} values, expected {}", spec().name, action.size(),
                                 spec().act_dim));
  }
  StepResult r;
  r.obs.resize(static_cast<size_t>(spec().obs_dim));
  const StepInfo info = step_into(action.data(), r.obs.data());
  r.reward = info.reward;
  r.terminated = info.terminated;
  r.truncated = info.truncated;
  r.cost = info.cost;
  return r;
}

void check_state(const std::string& env, const std::vector<double>& state, size_t expected) {
  if (state.size() != expected) {
    throw InputError(fmt::format("{}: state has {} values, expected {}", env, state.size(), expected));
  }
  for (size_t i = 0; i < state.size(); ++i) {
    if (!std::isfinite(state[i])) {
      throw InputError(fmt::format("{}: state value {} (index {}) is not finite", env, state[i], i));
    }
  }
}

std::vector<uint8_t> snapshot_bytes(const Env& env) {
  ByteWriter w;
  const auto& name = env.spec().name;
  w.put(static_cast<uint32_t>(name.size()));
  w.put_raw(name.data(), name.size());
  env.snapshot(w);
  return w.bytes();
}

void restore_bytes(Env& env, const std::vector<uint8_t>& bytes, const std::string& what) {
  ByteReader r(bytes.data(), bytes.size(), what);
  const auto length = r.get<uint32_t>();
  if (length > bytes.size()) throw Error(what + ": the environment's name is damaged");
  std::string name(length, '\0');
  r.get_raw(name.data(), length);
  if (name != env.spec().name) {
    throw Error(fmt::format("{}: holds a '{}' environment, not '{}'", what, name, env.spec().name));
  }
  env.restore(r);
  r.finish();
}

}  // namespace cdm::envs
