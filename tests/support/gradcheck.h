#pragma once
// Central finite differences against autograd, in double precision.

#include <functional>
#include <vector>

#include <torch/torch.h>

namespace cdm::test {

// Largest |autograd − finite difference| over every entry of `inputs` for the scalar f(),
// relative to max(1, |gradient|). Inputs must be double tensors that require grad.
inline double max_gradient_error(const std::function<torch::Tensor()>& f, std::vector<torch::Tensor> inputs,
                                 double h = 1e-6) {
  const auto out = f();
  const auto grads = torch::autograd::grad({out}, inputs, {}, /*retain_graph=*/false, /*create_graph=*/false,
                                           /*allow_unused=*/true);
  double worst = 0.0;
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < inputs.size(); ++i) {
    auto flat = inputs[i].view({-1});
    const auto g = grads[i].defined() ? grads[i].reshape({-1}) : torch::zeros_like(flat);
    for (int64_t j = 0; j < flat.numel(); ++j) {
      const double orig = flat[j].item<double>();
      flat[j] = orig + h;
      const double up = f().item<double>();
      flat[j] = orig - h;
      const double down = f().item<double>();
      flat[j] = orig;
      const double fd = (up - down) / (2 * h);
      const double ad = g[j].item<double>();
      worst = std::max(worst, std::abs(fd - ad) / std::max(1.0, std::abs(ad)));
    }
  }
  return worst;
}

// Reference directional derivative J(x)·dx of out = fn(x) by the double-backward trick (autograd only).
inline torch::Tensor reference_jvp(const std::function<torch::Tensor(const torch::Tensor&)>& fn, const torch::Tensor& x,
                                   const torch::Tensor& dx) {
  torch::AutoGradMode grad_mode(true);
  const auto xg = x.detach().requires_grad_(true);
  const auto y = fn(xg);
  const auto v = torch::zeros_like(y).requires_grad_(true);
  const auto g = torch::autograd::grad({y}, {xg}, {v}, /*retain_graph=*/true, /*create_graph=*/true)[0];
  return torch::autograd::grad({g}, {v}, {dx})[0];
}

}  // namespace cdm::test
