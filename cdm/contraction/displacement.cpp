#include "cdm/contraction/displacement.h"

#include "cdm/core/error.h"

namespace cdm::contraction {

void DisplacementConfig::visit(config::Visitor& v) {
  v.field("sigma", sigma, "standard deviation of the virtual displacements", config::positive());
  v.field("method", method, "propagation of the displacements: finite difference (paper) or exact JVP",
          {"finite_difference", "jvp"});
  v.renamed("displacement", "displacement.method");
  v.field("loop", loop, "closed: displaced states act with pi(x + xi); open: the action is held fixed (paper)",
          {"closed", "open"});
  v.field("reduce", reduce,
          "ensemble members in E_{t+1}: the energy of the combined model sum_k softmax(w)_k f_k (weighted, paper), "
          "or the mean or max of the members' energies",
          {"weighted", "mean", "max"});
}

Dynamics combined_dynamics(Dynamics f, std::function<torch::Tensor()> weights) {
  return [f = std::move(f), weights](const torch::Tensor& obs, const torch::Tensor& act) {
    const auto y = f(obs, act);
    const auto w = weights().view({-1, 1, 1});
    return (y * w).sum(0, /*keepdim=*/true);
  };
}

DynamicsTangent combined_tangent(DynamicsTangent f, std::function<torch::Tensor()> weights) {
  if (!f) return {};
  return [f = std::move(f), weights](const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& d_obs,
                                     const torch::Tensor& d_act) {
    auto [y, dy] = f(obs, act, d_obs, d_act);
    const auto w = weights().view({-1, 1, 1});
    return std::pair{(y * w).sum(0, /*keepdim=*/true), (dy * w).sum(0, /*keepdim=*/true)};
  };
}

torch::Tensor sample_displacements(const torch::Tensor& x, double sigma) { return torch::randn_like(x) * sigma; }

Displacements propagate(const Dynamics& f, const Controller& controller, const torch::Tensor& x,
                        const torch::Tensor& act, const torch::Tensor& xi, const DisplacementConfig& c,
                        bool differentiable, const Tangents& tangents) {
  const bool closed = c.loop == "closed";
  if (closed && !controller) throw Error("closed-loop displacements need a controller");
  Displacements d;
  d.xi = xi;
  if (c.method == "finite_difference") {
    torch::AutoGradMode grad_mode(differentiable);
    const auto xd = x + xi;
    const auto u0 = closed ? controller(x) : act;
    const auto u1 = closed ? controller(xd) : act;
    d.next_state = f(x, u0);
    d.delta_next = f(xd, u1) - d.next_state;
    return d;
  }
  if (tangents.f && (!closed || tangents.controller)) {
    torch::AutoGradMode grad_mode(differentiable);
    auto [u, du] = closed ? tangents.controller(x, xi) : std::pair{act, torch::zeros_like(act)};
    auto [y, dy] = tangents.f(x, u, xi, du);
    d.next_state = differentiable ? y : y.detach();
    d.delta_next = differentiable ? dy : dy.detach();
    return d;
  }
  // Exact JVP: with y = f(x), g(v) = Jᵀv is linear in v, so ∂(g·ξ)/∂v = Jξ.
  torch::AutoGradMode grad_mode(true);
  const auto xg = x.detach().requires_grad_(true);
  const auto u = closed ? controller(xg) : act;
  const auto y = f(xg, u);
  const auto v = torch::zeros_like(y).requires_grad_(true);
  const auto g = torch::autograd::grad({y}, {xg}, {v}, /*retain_graph=*/true, /*create_graph=*/true)[0];
  const auto jvp = torch::autograd::grad({g}, {v}, {xi}, /*retain_graph=*/differentiable,
                                         /*create_graph=*/differentiable)[0];
  d.next_state = differentiable ? y : y.detach();
  d.delta_next = differentiable ? jvp : jvp.detach();
  return d;
}

}  // namespace cdm::contraction
