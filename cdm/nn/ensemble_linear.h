#pragma once
// K independent affine layers evaluated as one batched matrix product.

#include <torch/torch.h>

namespace cdm::nn {

// y_k = x_k W_k + b_k for k = 0..K-1 in one batched product (nn::baddbmm). Input [K, B, in], output [K, B, out].
class EnsembleLinearImpl : public torch::nn::Module {
 public:
  EnsembleLinearImpl(int64_t members, int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& x);
  // relu(forward(x)) as one node (nn::baddbmm_relu).
  torch::Tensor forward_relu(const torch::Tensor& x);
  // Re-draws the weights (Xavier uniform per member) and zeroes the biases.
  void reset_parameters();

  int64_t members, in, out;
  torch::Tensor weight;  // [K, in, out]
  torch::Tensor bias;    // [K, 1, out]
};
TORCH_MODULE(EnsembleLinear);

}  // namespace cdm::nn
