#pragma once
// Training-mode batch normalisation, ReLU and inverted dropout of an ensemble's hidden layer as
// one autograd node: two passes over the activations forward and two backward, instead of the
// dozen or so of the separate operations (their elementwise passes and the per-element random
// numbers of torch::dropout cost about as much as the layer's matrix product).
//
// The node has a first-order backward only. Evaluation mode (running statistics, no dropout)
// and any higher-order or forward-mode differentiation use plain tensor operations instead.

#include <torch/torch.h>

namespace cdm::nn {

struct BatchNormReluDropout {
  torch::Tensor output;      // [K, B, W]
  torch::Tensor batch_mean;  // [K, 1, W], detached
  torch::Tensor batch_var;   // [K, 1, W], biased, detached
};

// h: [K, B, W] float32 on the CPU; gamma, beta: [K, 1, W]. Normalises each member's features
// over the batch (dim 1) with the batch's biased variance + eps, scales by gamma, shifts by beta,
// applies ReLU, then zeroes each element with probability p and scales the rest by 1/(1 − p).
// The dropout mask comes from LibTorch's default generator (seed_torch makes it reproducible).
BatchNormReluDropout batch_norm_relu_dropout(const torch::Tensor& h, const torch::Tensor& gamma,
                                             const torch::Tensor& beta, double p, double eps);

// Whether batch_norm_relu_dropout serves this input (float32, CPU, 3-d); callers fall back to
// the separate operations otherwise.
bool batch_norm_relu_dropout_supported(const torch::Tensor& h);

}  // namespace cdm::nn
