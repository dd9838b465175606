#pragma once
// The CDM agent (paper Algorithm 1) and, with algo = sac, the model-free SAC baseline on the same
// learner and networks.
//
// One iteration: collect experience with the stochastic policy (uniform random actions during the
// warm-up), SAC updates on a mix of real and model-rollout transitions (plus β_stab times the
// closed-loop contraction term), ensemble updates on bootstrap batches, metric updates on virtual
// displacements, and a refresh of the H-step model rollouts.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "cdm/agents/sac.h"
#include "cdm/agents/train_config.h"
#include "cdm/contraction/metric_learner.h"
#include "cdm/contraction/stability.h"
#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/data/replay_buffer.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/ensemble_trainer.h"
#include "envs/env.h"

namespace cdm::agents {

// Returns of the deterministic policy.
struct EvalResult {
  double mean = 0.0;
  double std = 0.0;
  std::vector<double> returns;
};

// What one iteration measured (NaN where a quantity was not computed in that iteration).
struct IterationStats {
  int64_t iteration = 0;
  int64_t env_steps = 0;
  double train_return = 0.0;     // mean return of the training episodes finished in the iteration
  double dynamics_loss = 0.0;    // mean normalised MSE of the ensemble updates
  double metric_loss = 0.0;      // mean L_metric
  double contraction_rate = 0.0; // fraction of sampled states with E_{t+1} ≤ α²E_t (last metric update)
  double energy_ratio = 0.0;     // mean E_{t+1}/E_t (last metric update)
  double policy_loss = 0.0;      // mean SAC actor loss
  double q_loss = 0.0;           // mean SAC critic loss
  double stability_loss = 0.0;   // β_stab-weighted stability term, averaged over all SAC updates
  double entropy_alpha = 0.0;    // entropy temperature α
  double beta_stab = 0.0;        // stability weight used in the iteration
  double metric_condition = 0.0; // mean condition number of M over a batch of real states
};

// Thrown when a loss or a parameter is not finite; names the quantity and the iteration.
class DivergenceError : public Error {
 public:
  using Error::Error;
};

class Agent {
 public:
  Agent(const TrainConfig& config, torch::Device device);

  // One iteration of Algorithm 1 (or of SAC).
  IterationStats iterate();
  // Mean ± std return of the deterministic policy over `episodes` episodes of an environment
  // instance of its own, seeded by `seed`.
  EvalResult evaluate(int episodes, uint64_t seed);
  // Adapts β_stab to an evaluation return.
  void adapt_stability(double eval_return) { stability_.update(eval_return); }

  int64_t env_steps() const { return env_steps_; }
  int64_t iteration() const { return iteration_; }
  double beta_stab() const { return stability_.value(); }
  const TrainConfig& config() const { return config_; }
  const envs::EnvSpec& env_spec() const { return env_->spec(); }

  // Writes every piece of state (networks, optimisers, normalisers, buffers, random states,
  // β_stab, counters) to `path` atomically: a temporary file, then a rename.
  void save(const std::string& path) const;
  // Loads what save() wrote. A checkpoint of another environment, algorithm or network size, or an
  // unreadable file, throws cdm::Error naming the problem before anything changes; an archive that
  // turns out incomplete part-way also throws, and the agent must not be used afterwards.
  void load(const std::string& path);

  SacLearner& learner() { return *sac_; }
  models::DynamicsEnsemble& model() { return model_; }
  models::ContractionMetric& metric() { return metric_; }
  const data::ReplayBuffer& replay() const { return *real_; }

 private:
  // The learned model closed by a policy's mean action, as the contraction terms see it.
  struct ClosedLoop {
    contraction::Dynamics f;
    contraction::Controller pi;
    contraction::Tangents tangents;
  };
  ClosedLoop closed_loop(models::GaussianPolicy& policy);
  bool model_based() const { return config_.algo == "cdm"; }
  bool stability_enabled() const;
  void collect_step(double& return_sum, int& episodes);
  void sac_update(IterationStats& stats, int& count);
  void train_model(IterationStats& stats);
  void train_metric(IterationStats& stats);
  void refresh_rollouts();
  std::string fingerprint() const;
  void check_finite(const char* what, double value) const;
  void check_parameters() const;

  TrainConfig config_;
  torch::Device device_;
  std::unique_ptr<envs::Env> env_;
  std::unique_ptr<SacLearner> sac_;
  models::DynamicsEnsemble model_{nullptr};
  std::unique_ptr<models::EnsembleTrainer> model_trainer_;
  models::ContractionMetric metric_{nullptr};
  std::unique_ptr<contraction::MetricLearner> metric_learner_;
  contraction::AdaptiveStabilityWeight stability_;
  std::unique_ptr<data::ReplayBuffer> real_, rollouts_;
  Rng rng_;          // actions during warm-up, batch indices
  std::vector<double> obs_, next_obs_, action_;
  double episode_return_ = 0.0;
  int64_t env_steps_ = 0, iteration_ = 0, model_trainings_ = 0;
};

}  // namespace cdm::agents
