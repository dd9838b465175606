#pragma once
// The algorithm registry: the one place that lists CDM, SAC and every baseline. The training loop,
// `cdm train/eval/config`, the benchmarks and the tests make algorithms and their configs only
// through it. A user's program adds algorithms of its own with register_algorithm().

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/run_config.h"

namespace cdm::experiments {

struct AlgorithmEntry {
  std::string name;
  std::string description;
  // The algorithm's settings with their defaults.
  std::function<std::unique_ptr<agents::AlgorithmSettings>()> make_settings;
  // The algorithm for a run config holding those settings, on `device`.
  std::function<std::unique_ptr<agents::Algorithm>(const agents::RunConfig&, torch::Device)> make;
};

// Every registered algorithm, in listing order: the built-in ones, then those registered later.
const std::vector<AlgorithmEntry>& algorithms();
std::vector<std::string> algorithm_names();
// Adds an algorithm; an empty or taken name, or a missing factory, throws cdm::ConfigError.
// Register before making configs; the registry is not synchronised.
void register_algorithm(AlgorithmEntry entry);
// Removes an algorithm registered with register_algorithm() (the built-in ones stay); false if
// there was none of that name.
bool unregister_algorithm(const std::string& name);
// The entry of `name`; an unknown name throws cdm::ConfigError listing the known ones.
const AlgorithmEntry& find_algorithm(const std::string& name);

// A run config of algorithm `algo` with its default settings (no preset applied).
agents::RunConfig make_run_config(const std::string& algo);
// The algorithm `name` for `config` (whose `algo` must be `name`), on `device`.
std::unique_ptr<agents::Algorithm> make_algorithm(const std::string& name, const agents::RunConfig& config,
                                                  torch::Device device);

}  // namespace cdm::experiments
