#include "cdm/nn/init.h"

#include <cmath>

namespace cdm::nn {

void xavier_uniform_(torch::Tensor& weight, int64_t fan_in, int64_t fan_out) {
  const double bound = std::sqrt(6.0 / static_cast<double>(fan_in + fan_out));
  torch::NoGradGuard no_grad;
  weight.uniform_(-bound, bound);
}

}  // namespace cdm::nn
