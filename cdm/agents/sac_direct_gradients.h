#pragma once
// The SAC learner's two gradient computations written out without autograd: the forward and
// backward passes of its tanh-Gaussian policy and twin critic on raw float32 buffers (nn::sgemm for
// the products, loops for bias, ReLU, the squashed sample and the losses), reused from update to
// update. At small networks (2 × 64, batch 100) the autograd path's time is mostly LibTorch's
// per-operation work (dispatch, graph, tensor allocation); here an update is 45 products (two hidden
// layers) and a dozen loops. It applies to float32 CPU networks of Linear/ReLU layers; SacLearner uses it when
// `sac.direct_gradients` is on (an extra policy loss's gradient is added by autograd). It computes the autograd path's
// losses and gradients up to float rounding and draws ε from LibTorch's generator in the same order
// and shapes, so that the two paths consume one random stream alike.

#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include "cdm/data/batch.h"
#include "cdm/models/gaussian_policy.h"
#include "cdm/models/twin_q.h"

namespace cdm::agents {

class SacDirectGradients {
 public:
  // The networks the gradients are for (handles: bind() takes their current buffers at each update).
  SacDirectGradients(models::GaussianPolicy policy, models::TwinQ critic, models::TwinQ target_critic);

  // Whether the networks allow it: float32 contiguous CPU parameters, a policy of Linear layers
  // with biases and ReLU between them, critics of two members.
  static bool supports(const models::GaussianPolicy& policy, const models::TwinQ& critic,
                       const models::TwinQ& target_critic);

  // Binds the networks' parameter and gradient buffers for one update; false (nothing bound, nothing
  // changed) where they no longer allow it (moved to another device or type). Call it, and have it
  // return true, before critic() and actor() of each update.
  bool bind();

  // The critic step: y = r + γ(1 − d)(min_i Q̄_i(s', a') − α log π(a'|s')), a' ~ π(·|s'); writes the
  // gradient of MSE(Q_1, y) + MSE(Q_2, y) into the critic parameters' .grad and returns that loss.
  double critic(const data::Batch& batch, float alpha, float gamma);

  struct ActorResult {
    double policy_loss;    // E[α log π(a|s) − min_i Q_i(s, a)]
    double log_prob_mean;  // E[log π(a|s)]
  };
  // The actor step at a ~ π(·|s) (reparameterised, the critics as they are now): writes the loss's
  // gradient into the policy parameters' .grad (the critics' .grad are left alone).
  ActorResult actor(const data::Batch& batch, float alpha);

 private:
  // One affine layer: y = x·Wᵀ + b with W [out, in] (the policy's Linear) or y = x·W + b with
  // W [in, out] (a critic member's slice of EnsembleLinear); gw, gb the same places in .grad.
  struct Layer {
    const float* w;
    const float* b;
    float* gw;
    float* gb;
    int64_t in, out;
    bool in_out;  // W stored [in, out]
  };
  // A network's layers with its activations and gradient buffers for B rows.
  struct Net {
    std::vector<Layer> layers;
    std::vector<std::vector<float>> act;  // act[l]: output of layer l (after ReLU on hidden layers), [B, out]
    std::vector<float> grad_a, grad_b;    // back-propagated gradients, [B, widest]
    std::vector<float> grad_in;           // gradient at the input, [B, in]
    void forward(const float* x, int64_t B);
    // From d(output) [B, out_last]: weight and bias gradients (when `weights`) and d(input) (when
    // `input`) into grad_in.
    void backward(const float* x, const float* d_out, int64_t B, bool weights, bool input);
  };

  static void fill_input(std::vector<float>& xa, const float* s, const float* a, int64_t B, int64_t n, int64_t m);
  void sample(const float* obs, int64_t B, Net& policy, torch::Tensor& eps, std::vector<float>& action,
              std::vector<float>& log_prob);

  models::GaussianPolicy policy_;
  models::TwinQ critic_, target_;
  int64_t obs_dim_, act_dim_;
  Net pi_, q_[2], target_q_[2];
  std::vector<float> xa_, action_, log_prob_, target_y_, d_q_, d_out_, g_action_, g_log_prob_;
  torch::Tensor eps_;
};

}  // namespace cdm::agents
