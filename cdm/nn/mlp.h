#pragma once
// The one MLP builder: Linear layers with ReLU (or tanh) between them, Xavier-uniform weights, zero
// biases.

#include <utility>
#include <vector>

#include <torch/torch.h>

namespace cdm::nn {

// The activation after each hidden layer.
enum class Activation { relu, tanh };

// Layer sizes of a multilayer perceptron.
struct MlpShape {
  int64_t in = 0;               // input width
  std::vector<int64_t> hidden;  // hidden widths (the activation after each)
  int64_t out = 0;              // output width (no activation)
  Activation activation = Activation::relu;
};

// Builds in → hidden… → out as a Sequential.
torch::nn::Sequential make_mlp(const MlpShape& shape);

// mlp->forward(x) with each Linear layer that has a bias and is followed by a ReLU evaluated as
// one node (nn::linear_relu); other layers run as they are. Equal to the Sequential's forward in
// values and gradients.
torch::Tensor mlp_forward(const torch::nn::Sequential& mlp, const torch::Tensor& x);

// Forward-mode pass: the MLP's output at x [B, in] and its directional derivative along dx [B, in]
// (J(x)·dx per row), in two streams through the same layers. Differentiable by autograd: float32 CPU
// networks of Linear layers with biases and ReLUs run the fused nn::mlp_tangent (first order),
// others tensor operations (any order).
std::pair<torch::Tensor, torch::Tensor> mlp_forward_tangent(const torch::nn::Sequential& mlp, const torch::Tensor& x,
                                                            const torch::Tensor& dx);

// Evaluates an MLP of Linear and ReLU layers into output buffers it keeps, one per Linear layer, so
// that repeated calls with inputs of one shape, type and device allocate no tensor buffer after the
// first. The returned output is overwritten by the next call. Not differentiable (use under NoGradGuard).
class MlpWorkspace {
 public:
  const torch::Tensor& forward(const torch::nn::Sequential& mlp, const torch::Tensor& x);

 private:
  std::vector<torch::Tensor> outputs_;
};

// Re-initialises the Linear layers of `mlp` orthogonally (Saxe et al. 2014) with zero biases: gain
// `hidden_gain` on the hidden layers, `out_gain` on the last (the PPO implementations' scheme).
void orthogonal_init(torch::nn::Sequential& mlp, double hidden_gain, double out_gain);

// Copies every parameter and buffer of `from` into `to` (same architecture).
void copy_parameters(const torch::nn::Module& from, torch::nn::Module& to);

// target ← (1 − tau)·target + tau·source over the parameters (Polyak averaging).
void polyak_update(const torch::nn::Module& source, torch::nn::Module& target, double tau);

// Switches off requires_grad on every parameter of a module for its lifetime and restores the
// previous flags afterwards: operations recorded meanwhile send no gradient to the module.
class FrozenParameters {
 public:
  explicit FrozenParameters(const torch::nn::Module& m);
  ~FrozenParameters();
  FrozenParameters(const FrozenParameters&) = delete;
  FrozenParameters& operator=(const FrozenParameters&) = delete;

 private:
  std::vector<torch::Tensor> params_;
  std::vector<bool> saved_;
};

// Total number of scalar parameters.
int64_t parameter_count(const torch::nn::Module& m);

}  // namespace cdm::nn
