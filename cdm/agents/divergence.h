#pragma once
// NaN/Inf checks of training quantities, naming the quantity and the iteration (shared by every
// runner).

#include <cstdint>

#include <torch/torch.h>

namespace cdm::agents {

// DivergenceError naming `what` and `iteration` when `value` is NaN or infinite.
void check_finite(const char* what, double value, int64_t iteration);
// DivergenceError naming `owner`, the parameter and `iteration` when a parameter is not finite.
void check_parameters(const char* owner, const torch::nn::Module& module, int64_t iteration);

}  // namespace cdm::agents
