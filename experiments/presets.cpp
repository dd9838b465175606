#include "experiments/presets.h"

#include <cstddef>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "cdm/core/embedded_text.h"
#include "cdm/core/error.h"

namespace cdm::experiments {
namespace detail {
extern const cdm::EmbeddedText kPresets[];
extern const std::size_t kPresets_count;
}  // namespace detail

std::string preset_text(const std::string& file) {
  for (std::size_t i = 0; i < detail::kPresets_count; ++i) {
    if (file == detail::kPresets[i].name) return std::string(detail::kPresets[i].text, detail::kPresets[i].size);
  }
  return "";
}

std::vector<std::string> preset_names(const std::string& algo) {
  std::vector<std::string> names;
  const std::string prefix = algo + "/";
  for (std::size_t i = 0; i < detail::kPresets_count; ++i) {
    const std::string n = detail::kPresets[i].name;
    if (n.rfind(prefix, 0) != 0) continue;
    const std::string preset = n.substr(prefix.size());
    if (preset.find('-') == std::string::npos) names.push_back(preset);
  }
  return names;
}

std::string default_preset(const std::string& algo) {
  return preset_text(algo + "/efficient").empty() ? std::string() : std::string("efficient");
}

void apply_preset(agents::RunConfig& config, const std::string& requested, const std::string& env) {
  const std::string name = requested.empty() ? default_preset(config.algo) : requested;
  if (name.empty()) return;
  const std::string file = config.algo + "/" + name;
  const std::string base = preset_text(file);
  if (base.empty() || name.find('-') != std::string::npos || name.find('/') != std::string::npos) {
    const auto valid = preset_names(config.algo);
    throw ConfigError(fmt::format("unknown preset '{}' for algorithm '{}'; valid presets: {}", name, config.algo,
                                  valid.empty() ? std::string("none") : fmt::format("{}", fmt::join(valid, ", "))));
  }
  config::apply_yaml(config, YAML::Load(base), "preset " + file);
  const std::string per_env = preset_text(file + "-" + env);
  if (!per_env.empty()) config::apply_yaml(config, YAML::Load(per_env), "preset " + file + "-" + env);
}

}  // namespace cdm::experiments
