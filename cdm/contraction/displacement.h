#pragma once
// Virtual displacements ξ propagated one step through a learned model.
//
// For a state batch x [B, n] and displacements ξ [B, n]:
//   finite_difference: δx' = f(x + ξ, u') − f(x, u)        (the paper's form)
//   jvp:               δx' = ∂f/∂x·ξ + ∂f/∂u·(∂π/∂x·ξ)     (exact: forward mode where the model and the
//                                                          controller provide it, else the double-backward trick)
// with u' = π(x + ξ), u = π(x) (closed loop, default) or u' = u = the given action (open loop; the
// ∂π/∂x term vanishes). f returns per-member predictions [K, B, n].

#include <functional>
#include <string>
#include <utility>

#include <torch/torch.h>

#include "cdm/core/config.h"

namespace cdm::contraction {

// One-step dynamics: next states [K, B, n] of obs [B, n] and actions [B, m].
using Dynamics = std::function<torch::Tensor(const torch::Tensor& obs, const torch::Tensor& act)>;
// Deterministic controller: actions [B, m] of obs [B, n].
using Controller = std::function<torch::Tensor(const torch::Tensor& obs)>;

// Forward-mode versions: (value, directional derivative) of the dynamics at (x, u) along (dx, du),
// ([K, B, n], [K, B, n]), and of the controller at x along dx ([B, m], [B, m]).
using DynamicsTangent = std::function<std::pair<torch::Tensor, torch::Tensor>(
    const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& d_obs, const torch::Tensor& d_act)>;
using ControllerTangent =
    std::function<std::pair<torch::Tensor, torch::Tensor>(const torch::Tensor& obs, const torch::Tensor& d_obs)>;
struct Tangents {
  DynamicsTangent f;               // empty: the JVP goes through double backward
  ControllerTangent controller;    // needed with f for the closed loop
};

// Virtual displacements (config section `displacement`; docs/design.md, "Where the project departs from the paper", points 2-5), ξ ~ N(0, σ²I).
// Fields are documented in visit().
struct DisplacementConfig : config::Section {
  double sigma = 0.01;
  std::string method = "jvp";
  std::string loop = "closed";
  std::string reduce = "weighted";
  void visit(config::Visitor& v) override;
};

// The propagated displacements.
struct Displacements {
  torch::Tensor xi;          // [B, n]
  torch::Tensor next_state;  // [K, B, n], f(x, u)
  torch::Tensor delta_next;  // [K, B, n], δx'
};

// The paper's combined model f_θ = Σ_k w_k f_k as one member ([1, B, n]), with the weights [K]
// read at each call (they are learned). Its linearisation is the weighted sum of the members'
// (Σ_k w_k ∂f_k), so its energy is reduce = "weighted".
Dynamics combined_dynamics(Dynamics f, std::function<torch::Tensor()> weights);
// The same for the forward-mode version; an empty f gives an empty result.
DynamicsTangent combined_tangent(DynamicsTangent f, std::function<torch::Tensor()> weights);

// Draws ξ ~ N(0, σ²I) of the shape and type of x (LibTorch's generator).
torch::Tensor sample_displacements(const torch::Tensor& x, double sigma);

// Propagates ξ through f. `controller` is used for the closed loop and ignored for the open loop
// (where `act` is used). With `differentiable`, δx' and f(x, u) keep their graph to the parameters
// of f and of the controller; otherwise they are detached. The JVP form uses `tangents` where they
// cover the loop (two forward streams instead of a forward and two backward passes); the result is
// the same.
Displacements propagate(const Dynamics& f, const Controller& controller, const torch::Tensor& x,
                        const torch::Tensor& act, const torch::Tensor& xi, const DisplacementConfig& config,
                        bool differentiable, const Tangents& tangents = {});

}  // namespace cdm::contraction
