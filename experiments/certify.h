#pragma once
// `cdm certify`: the stability certificate of a trained closed loop, measured on its learned model
// (where it has one) and on the true environment, written to DIR/certificate.json.
//
//   one-step   the fraction of sampled states where E_{t+1} ≤ α²E_t, for a random displacement,
//              for the worst of 32, and for the exact worst direction (generalised eigenvalue),
//              on states from the replay buffer and from a box around them (its per-dimension
//              range widened by 10 % on each side), each with a Wilson 95 % interval
//   decay      mean E_t/E_0 for t ≤ T through the model (linearised) and between pairs of nearby
//              true-environment trajectories (physical state perturbed by 1e-3 per dimension),
//              beside α^{2t}, and the fitted ‖δx_t‖ ≤ C·e^{−λt}·‖δx_0‖ of those pairs
//   basin      the fraction of start states, drawn from the reset distribution with its width ×1
//              and ×2, whose closed-loop episode ends in the environment's goal set and stays
//              there for its last `hold` steps (goal_set() states each), with a Wilson interval
//   theorem 2  m and M̄ (the metric's extreme eigenvalues over the samples), the model error ε on
//              held-out real transitions (those of the pairs' trajectories, never in the buffer),
//              the bound ε²/(1 − α)²·M̄/m, and the measured tracking error between true and model
//              closed-loop trajectories from the same start states
//
// A run without a metric (SAC, say) is certified under the Euclidean metric M = I; one without a
// model gets the true-environment parts only. The closed loop is the deterministic policy.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/run_config.h"
#include "cdm/contraction/certificate.h"

namespace cdm::experiments {

struct CertifyOptions {
  int64_t samples = 100000;  // states of each one-step sample (buffer, box)
  int horizon = 50;          // steps T of the decay measurements and the tracking error
  int basin_starts = 1000;   // start states per reset-width scale
  int pairs = 200;           // true-environment trajectory pairs
  int directions = 32;       // random displacements per state for the sampled worst case
  uint64_t seed = 0;         // every random draw of the certificate
};

// An environment's goal set for the basin of attraction; `contains` reads one observation.
struct GoalSet {
  std::string description;
  std::function<bool(const double* obs)> contains;
  int hold = 0;  // steps at the end of the episode the state must stay inside (0: the whole episode
                 // without termination)
};
// The goal set of a registered environment; none (nullopt) for tasks without an equilibrium
// (half_cheetah) and for unknown names.
std::optional<GoalSet> goal_set(const std::string& env_name);

struct DecayCurve {
  std::vector<double> mean_ratio;  // mean E_t/E_0, t = 0..T
  std::vector<int64_t> count;      // trajectories present at each t
};

struct Certificate {
  std::string algo, env, metric;  // metric: "learned" or "identity"
  bool has_model = false;
  double alpha = 0.0;
  int64_t env_steps = 0;
  CertifyOptions options;
  std::optional<contraction::OneStepCertificate> one_step_buffer, one_step_box;
  std::vector<double> model_decay;  // mean E_t/E_0 through the model (empty without one)
  DecayCurve true_decay;
  contraction::ExponentialFit true_fit;
  std::optional<GoalSet> goal;
  std::vector<std::pair<double, contraction::Proportion>> basin;  // (reset-width scale, fraction)
  // Theorem 2 (with a model).
  double lambda_min = 0.0, lambda_max = 0.0;
  double model_error_mean = 0.0, model_error_p95 = 0.0, model_error_max = 0.0;
  int64_t held_out = 0;
  double bound_max = 0.0, bound_mean = 0.0;  // ε²/(1−α)²·M̄/m with ε = max, mean error
  double tracking_error_max = 0.0;           // max over t ≤ T of mean ‖x_t^true − x_t^model‖²
  double tracking_error_final = 0.0;         // the same at t = T

  nlohmann::json to_json() const;
  // The short table `cdm certify` prints.
  std::string table() const;
};

// The certificate of a trained algorithm made from `config` (the library form; the algorithm must
// offer closed_loop_view()).
Certificate certify(agents::Algorithm& algorithm, const agents::RunConfig& config, const CertifyOptions& options);
// Loads DIR's config and latest checkpoint, certifies it and writes DIR/certificate.json.
Certificate certify_run(const std::string& run_dir, const CertifyOptions& options, const std::string& device = "");

}  // namespace cdm::experiments
