#pragma once
// Tanh-squashed Gaussian policy: MLP → (mean, log-std) → u ~ N(mean, std²) → a = c + s·tanh(u),
// with c, s the centre and half-width of the action box.

#include <vector>

#include <torch/torch.h>

#include "cdm/nn/mlp.h"

namespace cdm::models {

// Architecture and action box of a policy (paper Section 7.1.3: 2 × 256 ReLU).
struct GaussianPolicyOptions {
  int64_t obs_dim = 0;                    // observation width
  int64_t act_dim = 0;                    // action width
  std::vector<int64_t> hidden{256, 256};  // hidden widths
  double log_std_min = -20.0;             // lower clamp of the log standard deviation
  double log_std_max = 2.0;               // upper clamp of the log standard deviation
  std::vector<double> act_low;            // action lower bounds (native units); empty = −1
  std::vector<double> act_high;           // action upper bounds (native units); empty = +1
};

// A reparameterised sample: actions in native units with their log-density.
struct PolicySample {
  torch::Tensor action;       // [B, m], c + s·tanh(u)
  torch::Tensor log_prob;     // [B], log-density of `action` (tanh and scale corrections included)
  torch::Tensor mean_action;  // [B, m], c + s·tanh(mean), the deterministic action
};

class GaussianPolicyImpl : public torch::nn::Module {
 public:
  explicit GaussianPolicyImpl(const GaussianPolicyOptions& options);

  // Mean and clamped log-std of the pre-squash Gaussian, each [B, m].
  std::pair<torch::Tensor, torch::Tensor> distribution(const torch::Tensor& obs);
  // Draws a = c + s·tanh(mean + std·ε), ε ~ N(0, I) from LibTorch's generator; differentiable in the parameters.
  PolicySample sample(const torch::Tensor& obs);
  // The sample for the network's outputs: mean and unclamped log-std [B, m] and ε [B, m]. On float32
  // CPU tensors one autograd node (one loop each way); otherwise, and for composite_sample_from(),
  // the tensor ops. Both agree in values and gradients of any order.
  PolicySample sample_from(const torch::Tensor& mean, const torch::Tensor& raw_log_std, const torch::Tensor& eps);
  PolicySample composite_sample_from(const torch::Tensor& mean, const torch::Tensor& raw_log_std,
                                     const torch::Tensor& eps);
  // The deterministic (mean) action c + s·tanh(mean).
  torch::Tensor mean_action(const torch::Tensor& obs);

  // One action for one observation (obs_dim doubles) into `action` (act_dim doubles): the mean action,
  // or a sample drawn from LibTorch's generator. On CPU float parameters it reuses its buffers, so
  // that no tensor buffer is allocated per call after the first (one caller at a time).
  void act_into(const double* obs, double* action, bool deterministic);

  // Forward mode: the mean action at obs [B, n] and its directional derivative along d_obs [B, n], [B, m]
  // each. Differentiable by autograd.
  std::pair<torch::Tensor, torch::Tensor> mean_action_tangent(const torch::Tensor& obs, const torch::Tensor& d_obs);

  // log-density of a = c + s·tanh(u) for u = mean + std·ε:
  // Σ_j [log N(ε_j) − log std_j − log s_j − log(1 − tanh²(u_j))], the last term in the stable form
  // 2(log 2 − u − softplus(−2u)).
  static torch::Tensor squashed_log_prob(const torch::Tensor& eps, const torch::Tensor& log_std,
                                         const torch::Tensor& u, const torch::Tensor& scale);

  // The sample's kernel on raw float32 rows: B rows of mean and raw log-std (leading dimensions ld_mean,
  // ld_raw), ε, centre c and scale s ([B, m] and [m], contiguous) into action [B, m], log_prob [B] and
  // mean_action [B, m] (either of the last two may be null). sample_from() and act_into() run it.
  static void sample_rows(const float* mean, int64_t ld_mean, const float* raw_log_std, int64_t ld_raw,
                          const float* eps, const float* center, const float* scale, int64_t B, int64_t m,
                          double log_std_min, double log_std_max, float* action, float* log_prob, float* mean_action);
  // Its backward: the gradients of the mean and the raw log-std (written with leading dimensions
  // ld_g_mean, ld_g_raw) from those of action, log_prob and mean_action (each may be null: zero).
  static void sample_rows_backward(const float* mean, int64_t ld_mean, const float* raw_log_std, int64_t ld_raw,
                                   const float* eps, const float* scale, int64_t B, int64_t m, double log_std_min,
                                   double log_std_max, const float* g_action, const float* g_log_prob,
                                   const float* g_mean_action, float* g_mean, int64_t ld_g_mean, float* g_raw,
                                   int64_t ld_g_raw);

  const GaussianPolicyOptions& options() const { return options_; }
  // The network obs [B, n] → [mean, raw log-std] [B, 2m]: Linear layers with ReLU between them.
  const torch::nn::Sequential& net() const { return net_; }
  torch::Tensor scale, center;  // buffers [m]

 private:
  GaussianPolicyOptions options_;
  torch::nn::Sequential net_{nullptr};
  nn::MlpWorkspace workspace_;    // act_into()
  torch::Tensor obs_row_, eps_row_, act_row_;
};
TORCH_MODULE(GaussianPolicy);

}  // namespace cdm::models
