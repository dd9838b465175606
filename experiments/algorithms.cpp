#include "experiments/algorithms.h"

#include <fmt/format.h>

#include "baselines/cpo/cpo.h"
#include "baselines/learned_ccm/learned_ccm.h"
#include "baselines/mbpo/mbpo.h"
#include "baselines/pets/pets.h"
#include "baselines/ppo/ppo.h"
#include "baselines/td3/td3.h"
#include "cdm/agents/cdm_agent.h"
#include "cdm/agents/sac_agent.h"
#include "cdm/core/error.h"

namespace cdm::experiments {
namespace {

template <class Agent, class Settings>
AlgorithmEntry entry(std::string name, std::string description) {
  return {std::move(name), std::move(description), [] { return std::make_unique<Settings>(); },
          [](const agents::RunConfig& c, torch::Device d) { return std::make_unique<Agent>(c, d); }};
}

constexpr size_t kBuiltins = 8;  // the first entries of the list below

std::vector<AlgorithmEntry>& entries() {
  static std::vector<AlgorithmEntry> list = {
      entry<agents::CdmAgent, agents::CdmSettings>(
          "cdm", "Contraction Dynamics Model (paper Algorithm 1): ensemble, contraction metric, SAC with the "
                 "contraction term on model rollouts"),
      entry<agents::SacAgent, agents::SacSettings>("sac", "soft actor-critic on real transitions (model-free)"),
      entry<baselines::Mbpo, baselines::MbpoSettings>(
          "mbpo", "model-based policy optimisation (Janner et al. 2019): SAC on short rollouts of a probabilistic "
                  "ensemble"),
      entry<baselines::Pets, baselines::PetsSettings>(
          "pets", "probabilistic ensembles with trajectory sampling (Chua et al. 2018): CEM planning through the "
                  "ensemble"),
      entry<baselines::Td3, baselines::Td3Settings>(
          "td3", "twin delayed DDPG (Fujimoto et al. 2018): deterministic actor, twin critics, target smoothing "
                 "(model-free)"),
      entry<baselines::Ppo, baselines::PpoSettings>(
          "ppo", "proximal policy optimisation (Schulman et al. 2017): clipped surrogate on on-policy rollouts "
                 "(model-free)"),
      entry<baselines::Cpo, baselines::CpoSettings>(
          "cpo", "constrained policy optimisation (Achiam et al. 2017): trust-region steps within a cost budget "
                 "per episode (needs env.cost=true)"),
      entry<baselines::LearnedCcm, baselines::LearnedCcmSettings>(
          "learned_ccm", "learned CCM (C3M of Sun et al. 2020 on the learned ensemble): CDM's parts with C3M's dual "
                         "metric and discrete-time matrix condition as the SAC policy's penalty"),
  };
  return list;
}

}  // namespace

const std::vector<AlgorithmEntry>& algorithms() { return entries(); }

std::vector<std::string> algorithm_names() {
  std::vector<std::string> names;
  for (const auto& e : entries()) names.push_back(e.name);
  return names;
}

void register_algorithm(AlgorithmEntry e) {
  if (e.name.empty() || !e.make || !e.make_settings) {
    throw ConfigError("register_algorithm: an algorithm needs a name, a settings factory and a factory");
  }
  for (const auto& known : entries()) {
    if (known.name == e.name) {
      throw ConfigError(fmt::format("register_algorithm: an algorithm named '{}' is already registered", e.name));
    }
  }
  entries().push_back(std::move(e));
}

bool unregister_algorithm(const std::string& name) {
  auto& list = entries();
  for (size_t i = kBuiltins; i < list.size(); ++i) {
    if (list[i].name == name) {
      list.erase(list.begin() + static_cast<std::ptrdiff_t>(i));
      return true;
    }
  }
  return false;
}

const AlgorithmEntry& find_algorithm(const std::string& name) {
  for (const auto& e : entries())
    if (e.name == name) return e;
  throw ConfigError(fmt::format("unknown algorithm '{}'; known algorithms: {}", name,
                                fmt::join(algorithm_names(), ", ")));
}

agents::RunConfig make_run_config(const std::string& algo) {
  return agents::RunConfig(algo, find_algorithm(algo).make_settings(), algorithm_names());
}

std::unique_ptr<agents::Algorithm> make_algorithm(const std::string& name, const agents::RunConfig& config,
                                                  torch::Device device) {
  const auto& e = find_algorithm(name);
  if (config.algo != name) {
    throw ConfigError(fmt::format("make_algorithm: the config is of algorithm '{}', not '{}'", config.algo, name));
  }
  return e.make(config, device);
}

}  // namespace cdm::experiments
