#pragma once
// Weight initialisers.

#include <torch/torch.h>

namespace cdm::nn {

// Xavier/Glorot uniform on a [fan_in, fan_out] (or [K, fan_in, fan_out]) weight:
// U(±sqrt(6 / (fan_in + fan_out))), the same bound for every ensemble member.
void xavier_uniform_(torch::Tensor& weight, int64_t fan_in, int64_t fan_out);

}  // namespace cdm::nn
