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

std::vector<std::string> preset_names() {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < detail::kPresets_count; ++i) {
    const std::string n = detail::kPresets[i].name;
    if (n.find('-') == std::string::npos) names.push_back(n);
  }
  return names;
}

void apply_preset(agents::TrainConfig& config, const std::string& name, const std::string& env) {
  const std::string base = preset_text(name);
  if (base.empty() || name.find('-') != std::string::npos) {
    std::string valid;
    for (const auto& n : preset_names()) valid += (valid.empty() ? "" : ", ") + n;
    throw ConfigError(fmt::format("unknown preset '{}'; valid presets: {}", name, valid));
  }
  config::apply_yaml(config, YAML::Load(base), "preset " + name);
  const std::string per_env = preset_text(name + "-" + env);
  if (!per_env.empty()) config::apply_yaml(config, YAML::Load(per_env), "preset " + name + "-" + env);
}

}  // namespace cdm::experiments
