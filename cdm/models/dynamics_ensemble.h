#pragma once
// DynamicsEnsemble: K MLPs (x, u) → normalised Δx, evaluated as one batched module.
//
// Each member: (n + m) → [Linear → BatchNorm (per member) → ReLU → Dropout] × L → n.
// Inputs are normalised with the buffer's statistics of (x, u), targets are the
// normalised state changes (x' − x − μ_Δ)/σ_Δ. Learned weights w = softmax(w̃)
// combine the members' predictions.

#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "cdm/core/config.h"
#include "cdm/nn/ensemble_linear.h"
#include "cdm/nn/fused_tangent.h"

namespace cdm::models {

// Paper Section 7.1.3 / Appendix C: K = 5, 3 × 256 ReLU, batch norm, dropout 0.1.
// Fields are documented once, in visit() (`cdm config --markdown`).
struct DynamicsEnsembleConfig : config::Section {
  int members = 5;
  int hidden = 256;
  int layers = 3;
  bool batch_norm = true;
  double dropout = 0.1;
  bool learn_weights = true;
  std::string sampling = "random_member";
  double noise = 0.0;
  void visit(config::Visitor& v) override;
};

class DynamicsEnsembleImpl : public torch::nn::Module {
 public:
  DynamicsEnsembleImpl(int64_t obs_dim, int64_t act_dim, const DynamicsEnsembleConfig& config);

  // Normalised inputs [K, B, n + m] → normalised state changes [K, B, n].
  torch::Tensor forward_normalized(const torch::Tensor& input);
  // Per-member next states [K, B, n] from raw obs and actions ([B, ·] shared by the members, or [K, B, ·]).
  torch::Tensor predict_members(const torch::Tensor& obs, const torch::Tensor& act);
  // Forward mode (evaluation mode only): the per-member next states [K, B, n] and their directional
  // derivatives ∂f/∂x·d_obs + ∂f/∂u·d_act [K, B, n], in one pass of two streams. Shapes as for
  // predict_members; the tangents have the shapes of obs and act. Differentiable by autograd: on
  // float32 CPU tensors with no model parameter recording a gradient (frozen, or under NoGradGuard)
  // the fused nn::ensemble_tangent (first order in the inputs), otherwise tensor operations (any
  // order, the parameters too).
  std::pair<torch::Tensor, torch::Tensor> predict_members_tangent(const torch::Tensor& obs, const torch::Tensor& act,
                                                                  const torch::Tensor& d_obs,
                                                                  const torch::Tensor& d_act);
  // With config noise σ > 0, predict_mean and sample_next (the model as a simulator: rollouts,
  // planning) return f(x, u) + η, η ~ N(0, diag(σ·std_x)²) with std_x the per-dimension standard
  // deviation of the states the normalisers were fitted to (the replay buffer), drawn from
  // LibTorch's generator (paper Section 7.6). predict_members and the tangents stay noise-free:
  // the contraction terms linearise the model, and additive noise has no Jacobian.
  // Weighted mean of the members' next states, [B, n].
  torch::Tensor predict_mean(const torch::Tensor& obs, const torch::Tensor& act);
  // Next states for model rollouts, [B, n]: a uniformly random member per row (drawn from LibTorch's
  // generator) or the weighted mean, as the config says.
  torch::Tensor sample_next(const torch::Tensor& obs, const torch::Tensor& act);
  // Per-row uncertainty: variance of the members' next states, averaged over the state dims, [B].
  torch::Tensor variance(const torch::Tensor& obs, const torch::Tensor& act);
  // Combination weights softmax(w̃), [K].
  torch::Tensor weights() const;

  // Fits the input and target normalisers to transitions (obs [N, n], act [N, m], next_obs [N, n]).
  void fit_normalizers(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& next_obs);
  // Normalised input [.., n + m] and normalised target [.., n] of raw transitions.
  torch::Tensor normalize_input(const torch::Tensor& obs, const torch::Tensor& act) const;
  torch::Tensor normalize_target(const torch::Tensor& obs, const torch::Tensor& next_obs) const;
  // Training loss of per-member batches [K, B, ·]: mean over members of the normalised MSE (members'
  // gradients), plus Σ_k w_k·MSE_k with the MSEs held fixed (the weights' gradient). Returns
  // {loss to minimise, mean member MSE (detached)}.
  std::pair<torch::Tensor, torch::Tensor> loss(const torch::Tensor& obs, const torch::Tensor& act,
                                               const torch::Tensor& next_obs);

  int64_t obs_dim() const { return obs_dim_; }
  int64_t act_dim() const { return act_dim_; }
  int64_t members() const { return config_.members; }
  const DynamicsEnsembleConfig& config() const { return config_; }

  // Normaliser statistics (buffers, saved with the module).
  torch::Tensor in_mean, in_std, out_mean, out_std;

 private:
  // next + the configured model noise.
  torch::Tensor with_noise(const torch::Tensor& next) const;
  void update_running_stats(size_t layer, const torch::Tensor& mean, const torch::Tensor& var, int64_t rows);
  torch::Tensor batch_norm(size_t layer, const torch::Tensor& h);
  // Evaluation-mode batch norm of a layer as the affine map h·scale + shift: {scale, shift}.
  std::pair<torch::Tensor, torch::Tensor> eval_batch_norm(size_t layer) const;
  // The layers in evaluation mode for nn::ensemble_tangent (empty where a batch-norm parameter needs a
  // gradient: its affine map would be a constant there).
  nn::EnsembleTangentLayers tangent_layers() const;

  int64_t obs_dim_, act_dim_;
  DynamicsEnsembleConfig config_;
  std::vector<nn::EnsembleLinear> hidden_;
  nn::EnsembleLinear out_{nullptr};
  std::vector<torch::Tensor> bn_gamma_, bn_beta_, bn_mean_, bn_var_;
  torch::Tensor logits_;
};
TORCH_MODULE(DynamicsEnsemble);

}  // namespace cdm::models
