#pragma once
// Environments by name.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "envs/env.h"

namespace cdm::envs {

// One registered environment.
struct EnvEntry {
  std::string name;
  std::string description;
  std::function<std::unique_ptr<Env>(const EnvOptions&)> make;  // the bare environment
};

// Every registered environment, in listing order: the built-in ones, then those added with
// register_env().
const std::vector<EnvEntry>& registry();
// Adds an environment of the user's (e.g. a task of their own) to the registry, so that every
// algorithm and `make_env` can make it by name. Throws cdm::ConfigError when the name is empty or
// taken. Register before making environments; the registry is not synchronised.
void register_env(EnvEntry entry);
// Names of the registered environments.
std::vector<std::string> env_names();
// Whether `name` is registered.
bool is_registered(const std::string& name);
// The environment `name` with its time limit (options.max_episode_steps, or
// the environment's default). Throws cdm::ConfigError for an unknown name.
std::unique_ptr<Env> make_env(const std::string& name, const EnvOptions& options = {});
// Same, using options.name.
std::unique_ptr<Env> make_env(const EnvOptions& options);

}  // namespace cdm::envs
