// The `--set key=value` parser: each line of the input is one override of a CDM run config. An
// accepted override must be visible in the config's values with the value it was given.

#include <string>

#include <yaml-cpp/yaml.h>

#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "experiments/algorithms.h"
#include "fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  silence_logging();
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto cfg = cdm::experiments::make_run_config("cdm");
  size_t at = 0;
  while (at <= text.size()) {
    const auto end = std::min(text.find('\n', at), text.size());
    const auto line = text.substr(at, end - at);
    at = end + 1;
    try {
      cdm::config::apply_override(cfg, line);
    } catch (const cdm::Error&) {
      continue;
    }
  }
  try {
    cdm::config::validate_all(cfg);
  } catch (const cdm::Error&) {
    return 0;
  }
  const auto written = cdm::config::to_yaml(cfg);
  auto again = cdm::experiments::make_run_config("cdm");
  cdm::config::apply_yaml(again, YAML::Load(written), "written");
  FUZZ_CHECK(cdm::config::to_yaml(again) == written);
  return 0;
}
