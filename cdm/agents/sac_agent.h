#pragma once
// Model-free SAC (Haarnoja et al. 2018) as an algorithm: the SAC learner trained on real
// transitions only, collected by the off-policy runner. `--algo sac`.

#include <memory>
#include <string>
#include <vector>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/off_policy_runner.h"
#include "cdm/agents/run_config.h"
#include "cdm/agents/sac.h"

namespace cdm::agents {

// Sections `schedule` and `sac`.
struct SacSettings : AlgorithmSettingsOf<SacSettings> {
  OffPolicySchedule schedule;
  SacConfig sac;
  SacSettings();
  void visit(config::Visitor& v) override;
};

class SacAgent : public Algorithm {
 public:
  SacAgent(const RunConfig& config, torch::Device device);

  std::string name() const override { return "sac"; }
  const envs::EnvSpec& env_spec() const override { return runner_.spec(); }
  std::vector<std::string> stat_columns() const override;
  IterationStats iterate() override;
  EvalResult evaluate(int episodes, uint64_t seed) override;
  // The policy's mean action; no model, the Euclidean metric.
  ClosedLoopView closed_loop_view() override;
  int64_t env_steps() const override { return runner_.env_steps(); }
  int64_t iteration() const override { return runner_.iteration(); }
  std::string fingerprint() const override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;

  SacLearner& learner() { return *sac_; }
  OffPolicyRunner& runner() { return runner_; }

 private:
  SacSettings settings_;
  torch::Device device_;
  OffPolicyRunner runner_;
  std::unique_ptr<SacLearner> sac_;
};

// The learner's acting as the runner's policy.
OffPolicyRunner::Policy acting(SacLearner& learner, bool deterministic);
// The learner's deterministic policy (mean action and its tangent) and the replay buffer's states,
// without model or metric: the closed loop of a model-free SAC run, the start of a model-based one's.
ClosedLoopView policy_closed_loop_view(SacLearner& learner, const data::ReplayBuffer& replay);

}  // namespace cdm::agents
