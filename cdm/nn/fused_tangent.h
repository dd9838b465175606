#pragma once
// Forward mode through ReLU networks, fused: the primal stream h and the tangent stream dh of every
// layer share one matrix product (their rows stacked), and the bias, an affine map and the ReLU of
// both streams are one loop; the backward passes are one product per layer (and per kind of
// gradient) as well. The contraction terms run them: per metric update and stability term the
// ensemble's and the policy's tangent passes are most of the work. Both agree with the passes written
// as tensor operations (DynamicsEnsemble::predict_members_tangent, nn::mlp_forward_tangent on other
// networks, dtypes and devices) in values and first-order gradients.

#include <utility>
#include <vector>

#include <torch/torch.h>

namespace cdm::nn {

// The layers: hidden layer i maps h ↦ relu((h·weight[i] + bias[i])·scale[i] + shift[i]), the last
// (output) layer h ↦ h·weight.back() + bias.back(). Tangents follow the same maps' derivatives:
// dh ↦ (dh·weight[i])·scale[i]·[pre-activation > 0], dh ↦ dh·weight.back().
struct EnsembleTangentLayers {
  std::vector<torch::Tensor> weight;  // [K, in, out] per layer (hidden layers, then the output layer)
  std::vector<torch::Tensor> bias;    // [K, 1, out] per layer
  std::vector<torch::Tensor> scale;   // [K, 1, out] per hidden layer
  std::vector<torch::Tensor> shift;   // [K, 1, out] per hidden layer
};

// Whether ensemble_tangent() takes these layers and inputs: float32 CPU tensors of consistent shapes,
// none of the layers' tensors requiring a gradient while gradients are recorded.
bool ensemble_tangent_supported(const EnsembleTangentLayers& layers, const torch::Tensor& h, const torch::Tensor& dh);

// The last layer's outputs and their directional derivatives {y, dy}, each [K, B, out], for inputs h
// and tangents dh, both [B, in] (shared by the members) or [K, B, in]. Differentiable to first order
// in h and dh. Throws cdm::Error where ensemble_tangent_supported() is false.
std::pair<torch::Tensor, torch::Tensor> ensemble_tangent(const EnsembleTangentLayers& layers, const torch::Tensor& h,
                                                         const torch::Tensor& dh);

// A Linear layer (weight [out, in], bias [out]) and whether a ReLU follows it.
struct TangentMlpLayer {
  torch::Tensor weight, bias;
  bool relu = false;
};

// Whether mlp_tangent() takes these layers and inputs: float32 CPU, contiguous, widths that chain,
// x and dx [B, in] of equal shapes.
bool mlp_tangent_supported(const std::vector<TangentMlpLayer>& layers, const torch::Tensor& x, const torch::Tensor& dx);

// The network's output and its directional derivative along dx, {y, dy} [B, out]: differentiable to
// first order in x, dx and every layer's weight and bias. Throws cdm::Error where
// mlp_tangent_supported() is false.
std::pair<torch::Tensor, torch::Tensor> mlp_tangent(const std::vector<TangentMlpLayer>& layers, const torch::Tensor& x,
                                                    const torch::Tensor& dx);

}  // namespace cdm::nn
