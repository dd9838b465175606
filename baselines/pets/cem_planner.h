#pragma once
// The cross-entropy method over action sequences (PETS's planner, as in mbrl-lib's CEMOptimizer and
// TrajectoryOptimizer): each `plan` call starts from the previous solution shifted by one step (the
// last step at the box's centre), with the initial variance (ub − lb)²/16 per entry, and runs
// `iterations` rounds of: `population` sequences drawn from a normal truncated at ±2σ, with σ² capped
// so that ±2σ stays inside the action box; their values; the `elite_ratio` best; mean and variance
// moved towards the elites' by (1 − α). The plan is the final mean (mbrl-lib's return_mean_elites).
// The objective evaluates the whole population in one call. Draws come from LibTorch's generator.

#include <functional>
#include <vector>

#include <torch/torch.h>

#include "cdm/core/config.h"

namespace cdm::baselines {

// Defaults: mbrl-lib's PETS on cartpole (mbrl/examples/conf/overrides/pets_cartpole.yaml: horizon
// 15, 5 iterations, population 350, elite ratio 0.1, α 0.1; algorithm/pets.yaml: 20 particles).
// Fields are documented in visit().
struct CemConfig : config::Section {
  int horizon = 15;
  int population = 350;
  double elite_ratio = 0.1;
  int iterations = 5;
  double alpha = 0.1;
  int particles = 20;
  void visit(config::Visitor& v) override;
  // Elites per round: max(1, floor(elite_ratio · population)).
  int elites() const;
};

// Values [P] of action sequences [P, H, m].
using SequenceObjective = std::function<torch::Tensor(const torch::Tensor& sequences)>;

class CemPlanner {
 public:
  CemPlanner(const CemConfig& config, const std::vector<double>& act_low, const std::vector<double>& act_high,
             torch::Device device);

  // Forgets the warm start (a new episode): the solution becomes the box's centre.
  void reset();
  // Optimises the sequence, returns its first action [m] and keeps the rest as the next warm start.
  torch::Tensor plan(const SequenceObjective& objective);

  // The mean the next plan starts from, [H, m] (checkpoints keep it mid-episode).
  const torch::Tensor& warm_start() const { return warm_start_; }
  // Sets it; throws cdm::Error naming a tensor of another shape or a non-finite value.
  void set_warm_start(const torch::Tensor& mean);
  // The optimised sequence of the last plan, [H, m] (before the shift).
  const torch::Tensor& last_solution() const { return last_solution_; }
  // The best value seen by the last plan.
  double last_best_value() const { return last_best_; }
  // Samples of a standard normal truncated to [−2, 2], of `shape` (redrawn until inside).
  static torch::Tensor truncated_normal(at::IntArrayRef shape, const torch::TensorOptions& options);

 private:
  CemConfig config_;
  torch::Tensor low_, high_, centre_, initial_var_;  // [m] / [H, m]
  torch::Tensor warm_start_, last_solution_;         // [H, m]
  double last_best_ = 0.0;
};

}  // namespace cdm::baselines
