#pragma once
// The contraction metric's energies at two sets of states as one node: E = ξᵀM(x)ξ at the states x with
// displacements ξ and at the next states x' with their displacements δ, through one pass of the
// metric's network over the stacked rows [x; x'] and the softplus-Cholesky map of each row (factor
// entries, spectrum bound, ‖Lᵀξ‖² + ε‖ξ‖²) in one loop, with a backward pass of one product per layer
// and kind of gradient, in place of two network passes and a few dozen small LibTorch operations each
// way. ContractionMetricImpl::energies runs it on float32 CPU and falls back to the tensor operations
// elsewhere; both agree in values and first-order gradients (tests/models/fused_metric_energy_test.cpp).

#include <vector>

#include <torch/torch.h>

namespace cdm::models {

// The metric as the kernel reads it: Linear layers (weight [out, in], bias [out]) with a ReLU after
// every layer but the last, the input normalisation, and the factor map of contraction_metric.h.
struct MetricEnergyLayers {
  std::vector<torch::Tensor> weight;
  std::vector<torch::Tensor> bias;
  torch::Tensor in_mean, in_std;  // [n]
  double diag_offset = 0.01;
  double offdiag_scale = 0.1;
  double epsilon = 1e-3;
  double room = 0.0;  // m̄ − ε, the bound of ‖L‖²_F; ≤ 0: unbounded
};

struct FusedMetricEnergies {
  torch::Tensor now;         // [B]: ξᵀM(x)ξ
  torch::Tensor next;        // [R]: δᵀM(x')δ
  torch::Tensor factor_now;  // [B, n(n+1)/2]: the packed factor L(x) (row-major lower triangle, bound applied)
};

// Whether fused_metric_energy() takes these layers and inputs: float32 CPU, contiguous layers that
// chain from n to n(n+1)/2, x and xi [B, n], next and delta [R, n].
bool fused_metric_energy_supported(const MetricEnergyLayers& layers, const torch::Tensor& x, const torch::Tensor& xi,
                                   const torch::Tensor& next, const torch::Tensor& delta);

// The energies and the factor at x; differentiable to first order in x, xi, next, delta and every
// layer's weight and bias. Throws cdm::Error where fused_metric_energy_supported() is false.
FusedMetricEnergies fused_metric_energy(const MetricEnergyLayers& layers, const torch::Tensor& x,
                                        const torch::Tensor& xi, const torch::Tensor& next, const torch::Tensor& delta);

}  // namespace cdm::models
