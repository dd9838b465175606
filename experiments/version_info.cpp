#include "experiments/version_info.h"

#include <fmt/format.h>
#include <torch/version.h>

#include "cdm/core/version.h"

namespace cdm::experiments {

std::string torch_version() { return TORCH_VERSION; }

std::string version_string() { return fmt::format("cdm {} (LibTorch {})", CDM_VERSION, torch_version()); }

}  // namespace cdm::experiments
