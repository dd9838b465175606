#pragma once
// ProbabilisticEnsemble: K Gaussian MLPs (x, u) → N(μ, diag σ²) over the targets (Δx, and the
// reward r where the algorithm learns it: [Δx, r]), as PETS and MBPO use them (Chua et al. 2018;
// Janner et al. 2019; the mbrl-lib GaussianMLP).
//
// Each member: (n + m) → [EnsembleLinear → SiLU] × L → EnsembleLinear → (μ, log σ²). Inputs are
// normalised with the training data's mean and standard deviation; targets are in their own units.
// The log-variance is soft-bounded by learned bounds shared by the members:
//   log σ² ← max − softplus(max − log σ²),  log σ² ← min + softplus(log σ² − min)
// (max starts at 0.5, min at −10). The training loss is the Gaussian negative log-likelihood
// without its constants, averaged over rows and target dimensions and summed over the members,
//   Σ_k mean_{b,j} [(μ_kbj − y_kbj)² e^{−log σ²_kbj} + log σ²_kbj],
// plus 0.01·(Σ max − Σ min). E elite members (the lowest validation MSE, chosen by the trainer)
// serve the predictions.
//
// Propagation of particles (rows) through the elites:
//   ts1          each row draws an elite at every step (a random permutation of the rows dealt
//                round-robin to the elites, so every elite gets an equal share; mbrl-lib's scheme);
//   ts_inf       each row keeps the elite it drew when the propagator was made (TS∞);
//   expectation  the mean of the elites' means, without noise.
// The TS modes sample y ~ N(μ, σ²) of the row's elite. Every mode runs one batched network call per
// step: rows are grouped by member into one [E, R, ·] tensor.

#include <string>
#include <vector>

#include <torch/torch.h>

#include "cdm/core/config.h"
#include "cdm/nn/ensemble_linear.h"

namespace cdm::models {

// Defaults: the published MBPO/PETS model (jannerm/mbpo mbpo/models/constructor.py; mbrl-lib
// dynamics_model/gaussian_mlp_ensemble.yaml): 7 members, 5 elites, 4 × 200 SiLU. The log-variance
// bounds are learned as in jannerm/mbpo (bnn.py); mbrl-lib fixes them (learn_logvar_bounds: false).
// Fields are documented once, in visit() (`cdm config --markdown`).
struct ProbabilisticEnsembleConfig : config::Section {
  int members = 7;
  int elites = 5;
  int hidden = 200;
  int layers = 4;
  std::string propagation = "ts1";
  double logvar_bound_penalty = 0.01;
  bool learn_logvar_bounds = true;
  double noise = 0.0;
  void visit(config::Visitor& v) override;
};

// ConfigError naming `<section>.elites` when the elites outnumber the members.
void validate_ensemble_config(const ProbabilisticEnsembleConfig& config, const std::string& section);

// Per-member Gaussians in target units: [E, R, d] each.
struct GaussianPrediction {
  torch::Tensor mean, logvar;
};

// The Gaussian negative log-likelihood without constants, mean over the last two dims and summed
// over the first: Σ_k mean_{b,j} [(μ − y)² e^{−log σ²} + log σ²]. Shapes [K, B, d].
torch::Tensor gaussian_nll(const torch::Tensor& mean, const torch::Tensor& logvar, const torch::Tensor& target);

class ProbabilisticEnsembleImpl : public torch::nn::Module {
 public:
  // `learn_reward`: one more target, the reward, after the state change.
  ProbabilisticEnsembleImpl(int64_t obs_dim, int64_t act_dim, bool learn_reward,
                            const ProbabilisticEnsembleConfig& config);

  // Normalised inputs [E, R, n + m] → Gaussians of the members `members` (int64 [E], indices into
  // 0..K−1; undefined = all K members, E = K).
  GaussianPrediction forward_normalized(const torch::Tensor& input, const torch::Tensor& members = {});
  // Gaussians of raw (obs, act) rows: [R, ·] shared by the members, or [E, R, ·] one slice per member.
  GaussianPrediction predict(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& members = {});

  // Loss of per-member batches [K, B, ·] (member k trains on slice k): Σ_k NLL_k + the bound
  // penalty. `reward` [K, B] is read when the model learns the reward.
  torch::Tensor loss(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& next_obs,
                     const torch::Tensor& reward);
  // Mean squared error of every member's mean over rows and target dims, [K] (no gradient).
  torch::Tensor member_mse(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& next_obs,
                           const torch::Tensor& reward);
  // Targets [.., d] of raw transitions: [next_obs − obs, reward].
  torch::Tensor targets(const torch::Tensor& obs, const torch::Tensor& next_obs, const torch::Tensor& reward) const;

  // Fits the input normaliser to the rows (obs [N, n], act [N, m]).
  void fit_input_normalizer(const torch::Tensor& obs, const torch::Tensor& act);
  // (input − in_mean) / in_std, an input of (numerically) constant value only centred.
  torch::Tensor normalize_input(const torch::Tensor& obs, const torch::Tensor& act) const;

  // Elite member indices, int64 [E] (initially the first E members).
  const torch::Tensor& elites() const { return elites_; }
  void set_elites(const torch::Tensor& members);

  int64_t obs_dim() const { return obs_dim_; }
  int64_t act_dim() const { return act_dim_; }
  int64_t target_dim() const { return target_dim_; }
  bool learns_reward() const { return learn_reward_; }
  int64_t members() const { return config_.members; }
  const ProbabilisticEnsembleConfig& config() const { return config_; }

  // The learned log-variance bounds, [d] each.
  torch::Tensor max_logvar, min_logvar;
  // Input normaliser statistics (buffers, saved with the module).
  torch::Tensor in_mean, in_std;

 private:
  int64_t obs_dim_, act_dim_, target_dim_;
  bool learn_reward_;
  ProbabilisticEnsembleConfig config_;
  std::vector<nn::EnsembleLinear> hidden_;
  nn::EnsembleLinear out_{nullptr};
  torch::Tensor elites_;  // buffer, int64 [E]
};
TORCH_MODULE(ProbabilisticEnsemble);

// One step of a batch of particles: next observations [B, n] and, when the model learns it, the
// reward [B] (undefined otherwise).
struct ModelStep {
  torch::Tensor next_obs, reward;
};

// Propagates B particles through the elites in one of the modes above. Draws come from LibTorch's
// generator. No gradient.
class Propagator {
 public:
  enum class Mode { ts1, ts_inf, expectation };
  // Mode by name: "ts1", "ts_inf", "expectation" (anything else throws cdm::ConfigError).
  static Mode mode_of(const std::string& name);

  Propagator(ProbabilisticEnsemble model, Mode mode, int64_t particles);
  // Observations [B, n] and actions [B, m] → the next step.
  ModelStep step(const torch::Tensor& obs, const torch::Tensor& act);
  // The model member (index into 0..K−1) each particle used in the last step, int64 [B]
  // (undefined for the expectation).
  const torch::Tensor& last_members() const { return last_members_; }

 private:
  // A fresh balanced assignment: particle → elite slot in 0..E−1.
  torch::Tensor draw_slots() const;

  ProbabilisticEnsemble model_;
  Mode mode_;
  int64_t particles_;
  torch::Tensor slots_, last_members_;
};

}  // namespace cdm::models
