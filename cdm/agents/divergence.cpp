#include "cdm/agents/divergence.h"

#include <cmath>

#include <fmt/format.h>

#include "cdm/agents/algorithm.h"

namespace cdm::agents {

void check_finite(const char* what, double value, int64_t iteration) {
  if (!std::isfinite(value)) {
    throw DivergenceError(fmt::format("{} is not finite ({}) at iteration {}", what, value, iteration));
  }
}

void check_parameters(const char* owner, const torch::nn::Module& module, int64_t iteration) {
  for (const auto& p : module.named_parameters()) {
    if (!torch::isfinite(p.value()).all().item<bool>()) {
      throw DivergenceError(fmt::format("parameter {}.{} is not finite at iteration {}", owner, p.key(), iteration));
    }
  }
}

}  // namespace cdm::agents
