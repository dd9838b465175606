#pragma once
// The training presets of configs/*.yaml, embedded in the program.

#include <string>
#include <vector>

#include "cdm/agents/train_config.h"

namespace cdm::experiments {

// Names of the presets (files without a dash: `efficient`, `paper`).
std::vector<std::string> preset_names();
// Applies preset `name`, then its environment file `name-<env>` when there is one.
// An unknown preset throws ConfigError listing the valid ones.
void apply_preset(agents::TrainConfig& config, const std::string& name, const std::string& env);
// The YAML text of an embedded file (`paper`, `paper-half_cheetah`, ...); empty when absent.
std::string preset_text(const std::string& file);

}  // namespace cdm::experiments
