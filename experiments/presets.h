#pragma once
// The training presets of `configs/<algo>/*.yaml`, embedded in the program. Each algorithm has its
// own: `efficient` (its default, fitted to a two-core machine) and `paper` (the published
// protocol), each optionally refined per environment by `<preset>-<env>.yaml`.

#include <string>
#include <vector>

#include "cdm/agents/run_config.h"

namespace cdm::experiments {

// Names of the presets of `algo` (files without a dash).
std::vector<std::string> preset_names(const std::string& algo);
// The preset used when none is named: `efficient` where the algorithm has one, else none ("").
std::string default_preset(const std::string& algo);
// Applies preset `name` of config.algo, then its environment file `name-<env>` when there is one.
// An empty name applies default_preset(). An unknown preset throws ConfigError listing the valid ones.
void apply_preset(agents::RunConfig& config, const std::string& name, const std::string& env);
// The YAML text of an embedded file (`cdm/paper`, `cdm/paper-half_cheetah`, ...); empty when absent.
std::string preset_text(const std::string& file);

}  // namespace cdm::experiments
