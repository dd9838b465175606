#pragma once
// The evaluations `cdm eval --record` keeps beside a run: DIR/evaluations.json, one entry per
// condition (observation noise, model noise, episodes, evaluation seed, overrides). Recording a
// condition again replaces its entry; `cdm report` reads them (experiments/report/run_data.h).

#include <cstdint>
#include <string>
#include <vector>

namespace cdm::experiments {

struct EvaluationRecord {
  // The condition.
  double obs_noise = 0.0;    // fraction of each observation dimension's replay-buffer std
  double model_noise = 0.0;  // model.noise where the policy acts through its model
  int episodes = 0;
  bool run_seed = true;      // evaluated from the run's own evaluation start states
  uint64_t seed = 0;         // the evaluation seed used
  std::vector<std::string> sets;  // --set overrides of the evaluation
  // What it measured.
  int64_t env_steps = 0;     // of the checkpoint evaluated
  double mean = 0.0, std = 0.0, cost = 0.0;
  std::vector<double> returns;

  bool same_condition(const EvaluationRecord& o) const;
  // "obs noise 0.1, 30 episodes"; "no noise, 30 episodes"; with the seed where it is not the run's
  // and the overrides.
  std::string condition() const;
  bool noisy() const { return obs_noise > 0 || model_noise > 0; }
};

inline constexpr const char* kEvaluationsFile = "evaluations.json";

// DIR/evaluations.json's records (none when the file is absent). Throws cdm::InputError naming the
// file when it is not a valid record list.
std::vector<EvaluationRecord> read_evaluations(const std::string& run_dir);

// Adds `record` to DIR/evaluations.json, replacing the entry of the same condition; written
// atomically (a failed write leaves the file as it was).
void record_evaluation(const std::string& run_dir, const EvaluationRecord& record);

}  // namespace cdm::experiments
