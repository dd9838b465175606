#pragma once
// TD3 (Fujimoto et al. 2018) as an algorithm: the TD3 learner on real transitions collected by the
// off-policy runner, exploring with μ(s) plus Gaussian noise clipped to the action box. `--algo td3`.

#include <memory>
#include <string>
#include <vector>

#include "baselines/td3/td3_learner.h"
#include "cdm/agents/algorithm.h"
#include "cdm/agents/off_policy_runner.h"
#include "cdm/agents/run_config.h"

namespace cdm::baselines {

// Sections `schedule` (one update per env step) and `td3`.
struct Td3Settings : agents::AlgorithmSettingsOf<Td3Settings> {
  agents::OffPolicySchedule schedule;
  Td3Config td3;
  Td3Settings();
  void visit(config::Visitor& v) override;
};

class Td3 : public agents::Algorithm {
 public:
  Td3(const agents::RunConfig& config, torch::Device device);

  std::string name() const override { return "td3"; }
  const envs::EnvSpec& env_spec() const override { return runner_.spec(); }
  std::vector<std::string> stat_columns() const override;
  agents::IterationStats iterate() override;
  agents::EvalResult evaluate(int episodes, uint64_t seed) override;
  // The actor μ(s) over the replay buffer, under the Euclidean metric, without model parts.
  agents::ClosedLoopView closed_loop_view() override;
  int64_t env_steps() const override { return runner_.env_steps(); }
  int64_t iteration() const override { return runner_.iteration(); }
  std::string fingerprint() const override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;

  Td3Learner& learner() { return *td3_; }
  agents::OffPolicyRunner& runner() { return runner_; }

 private:
  // μ(s) + N(0, (σ·half-width)²) from the runner's stream, clipped to the box.
  void explore(const double* obs, double* action);

  Td3Settings settings_;
  torch::Device device_;
  agents::OffPolicyRunner runner_;
  std::unique_ptr<Td3Learner> td3_;
};

}  // namespace cdm::baselines
