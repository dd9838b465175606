#include "cdm/models/twin_q.h"

#include <string>

#include "cdm/core/error.h"

namespace cdm::models {

TwinQImpl::TwinQImpl(const TwinQOptions& o) : options_(o) {
  if (o.obs_dim <= 0 || o.act_dim <= 0) throw Error("TwinQ: obs_dim and act_dim must be positive");
  int64_t width = o.obs_dim + o.act_dim;
  std::vector<int64_t> sizes = o.hidden;
  sizes.push_back(1);
  for (size_t i = 0; i < sizes.size(); ++i) {
    layers_.push_back(register_module("layer" + std::to_string(i), nn::EnsembleLinear(2, width, sizes[i])));
    width = sizes[i];
  }
}

torch::Tensor TwinQImpl::forward(const torch::Tensor& obs, const torch::Tensor& act) {
  auto h = torch::cat({obs, act}, -1).unsqueeze(0).expand({2, -1, -1});
  for (size_t i = 0; i < layers_.size(); ++i) {
    h = i + 1 < layers_.size() ? layers_[i]->forward_relu(h) : layers_[i]->forward(h);
  }
  return h.squeeze(-1);
}

torch::Tensor TwinQImpl::min_q(const torch::Tensor& obs, const torch::Tensor& act) {
  return std::get<0>(forward(obs, act).min(0));
}

}  // namespace cdm::models
