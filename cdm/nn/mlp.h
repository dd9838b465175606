#pragma once
// The one MLP builder: Linear layers with ReLU between them, Xavier-uniform weights, zero biases.

#include <vector>

#include <torch/torch.h>

namespace cdm::nn {

// Layer sizes of a multilayer perceptron.
struct MlpShape {
  int64_t in = 0;               // input width
  std::vector<int64_t> hidden;  // hidden widths (ReLU after each)
  int64_t out = 0;              // output width (no activation)
};

// Builds in → hidden… → out as a Sequential.
torch::nn::Sequential make_mlp(const MlpShape& shape);

// Copies every parameter and buffer of `from` into `to` (same architecture).
void copy_parameters(const torch::nn::Module& from, torch::nn::Module& to);

// target ← (1 − tau)·target + tau·source over the parameters (Polyak averaging).
void polyak_update(const torch::nn::Module& source, torch::nn::Module& target, double tau);

// Total number of scalar parameters.
int64_t parameter_count(const torch::nn::Module& m);

}  // namespace cdm::nn
