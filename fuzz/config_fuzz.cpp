// The YAML config loader with overrides: a YAML document (the config file), then after a line
// `--set` one `key=value` override per line, applied to the run config of the algorithm the
// document's `algo` names (cdm without one), as `cdm train --config F --set ...` does. A config
// that loads and validates must survive its own to_yaml() unchanged.

#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>

#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "experiments/algorithms.h"
#include "fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  silence_logging();
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto split = text.find("\n--set\n");
  const std::string yaml = text.substr(0, split);
  std::string algo = "cdm";
  std::optional<cdm::agents::RunConfig> cfg;
  try {
    YAML::Node node;
    try {
      node = YAML::Load(yaml);
    } catch (const YAML::Exception&) {
      return 0;  // load_file reports it as a syntax error
    }
    if (node.IsMap() && node["algo"] && node["algo"].IsScalar()) algo = node["algo"].Scalar();
    cfg = cdm::experiments::make_run_config(algo);
    cdm::config::apply_yaml(*cfg, node, "fuzz.yaml");
    if (split != std::string::npos) {
      size_t at = split + 7;
      while (at <= text.size()) {
        const auto end = std::min(text.find('\n', at), text.size());
        const auto line = text.substr(at, end - at);
        if (!line.empty()) cdm::config::apply_override(*cfg, line);
        at = end + 1;
      }
    }
    cdm::config::validate_all(*cfg);
  } catch (const cdm::Error&) {
    return 0;
  }
  // The resolved config written out loads back to the same text.
  const auto written = cdm::config::to_yaml(*cfg);
  auto again = cdm::experiments::make_run_config(cfg->algo);
  cdm::config::apply_yaml(again, YAML::Load(written), "written");
  cdm::config::validate_all(again);
  FUZZ_CHECK(cdm::config::to_yaml(again) == written);
  return 0;
}
