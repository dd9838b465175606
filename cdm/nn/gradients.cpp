#include "cdm/nn/gradients.h"

namespace cdm::nn {

void clip_grad_norm(const std::vector<torch::Tensor>& params, double max_norm) {
  if (max_norm <= 0.0) return;
  std::vector<torch::Tensor> norms;
  for (const auto& p : params)
    if (p.grad().defined()) norms.push_back(p.grad().norm());
  if (norms.empty()) return;
  const auto total = torch::stack(norms).norm();
  const auto coef = (total + 1e-6).reciprocal().mul_(max_norm).clamp_max_(1.0);
  for (const auto& p : params)
    if (p.grad().defined()) p.mutable_grad().mul_(coef);
}

void set_grads_to_none(const std::vector<torch::Tensor>& params) {
  for (const auto& p : params) p.mutable_grad() = torch::Tensor();
}

}  // namespace cdm::nn
