#include "envs/registry.h"

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "envs/cartpole_continuous.h"
#include "envs/half_cheetah.h"
#include "envs/pendulum.h"
#include "envs/reacher.h"
#include "envs/walker2d.h"
#include "envs/wrappers.h"

namespace cdm::envs {

namespace {

std::vector<EnvEntry>& entries() {
  static std::vector<EnvEntry> entries = {
      {"pendulum", "Pendulum-v1: swing up and balance a rod (Gymnasium semantics)",
       [](const EnvOptions& o) { return std::make_unique<Pendulum>(o); }},
      {"cartpole_continuous", "continuous CartPole (mbrl-lib): balance a pole on a cart, force 10a",
       [](const EnvOptions& o) { return std::make_unique<CartPoleContinuous>(o); }},
      {"reacher", "Reacher-v4 (MuJoCo; env.version=5 for v5): move a two-link arm's fingertip to a target",
       [](const EnvOptions& o) { return std::make_unique<Reacher>(o); }},
      {"half_cheetah", "HalfCheetah-v4 (MuJoCo; v5 is identical): run forward with a planar cheetah",
       [](const EnvOptions& o) { return std::make_unique<HalfCheetah>(o); }},
      {"walker2d", "Walker2d-v4 (MuJoCo; env.version=5 for v5): walk forward with a planar biped without falling",
       [](const EnvOptions& o) { return std::make_unique<Walker2d>(o); }},
  };
  return entries;
}

}  // namespace

const std::vector<EnvEntry>& registry() { return entries(); }

void register_env(EnvEntry entry) {
  if (entry.name.empty() || !entry.make) throw ConfigError("register_env: an environment needs a name and a factory");
  if (is_registered(entry.name)) {
    throw ConfigError(fmt::format("register_env: an environment named '{}' is already registered", entry.name));
  }
  entries().push_back(std::move(entry));
}

std::vector<std::string> env_names() {
  std::vector<std::string> names;
  for (const auto& e : registry()) names.push_back(e.name);
  return names;
}

bool is_registered(const std::string& name) {
  for (const auto& e : registry())
    if (e.name == name) return true;
  return false;
}

std::unique_ptr<Env> make_env(const std::string& name, const EnvOptions& options) {
  for (const auto& e : registry()) {
    if (e.name != name) continue;
    auto env = e.make(options);
    if (options.cost) {
      const auto c = env->constraint();
      if (c.quantity.empty()) {
        throw ConfigError(fmt::format("config key 'env.cost': environment '{}' defines no constraint", name));
      }
      env = std::make_unique<CostSignal>(std::move(env), options.cost_threshold > 0 ? options.cost_threshold
                                                                                      : c.threshold);
    }
    if (!options.observation_noise.empty()) {
      env = std::make_unique<ObservationNoise>(std::move(env), options.observation_noise);
    }
    const int limit = options.max_episode_steps > 0 ? options.max_episode_steps : env->spec().max_episode_steps;
    if (limit > 0) env = std::make_unique<TimeLimit>(std::move(env), limit);
    return env;
  }
  std::string names;
  for (const auto& n : env_names()) names += (names.empty() ? "" : ", ") + n;
  throw ConfigError(fmt::format("unknown environment '{}'; registered: {}", name, names));
}

std::unique_ptr<Env> make_env(const EnvOptions& options) { return make_env(options.name, options); }

}  // namespace cdm::envs
