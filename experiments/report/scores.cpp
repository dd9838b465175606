#include "experiments/report/scores.h"

#include <random>

#include "cdm/agents/evaluation.h"

namespace cdm::experiments::report {

std::optional<ReferenceScore> reference_score(const std::string& env) {
  const std::string paper = "the paper's Table 4 CDM score";
  if (env == "pendulum") return ReferenceScore{-127.0, paper + " (a cost of 127)"};
  if (env == "cartpole_continuous") {
    return ReferenceScore{200.0, "the maximum return of a 200-step trial (the paper's Table 4 gives 1012)"};
  }
  if (env == "reacher") return ReferenceScore{-4.6, paper + " (a cost of 4.6)"};
  if (env == "half_cheetah") return ReferenceScore{5890.0, paper};
  if (env == "walker2d") return ReferenceScore{4680.0, paper};
  return std::nullopt;
}

double random_policy_return(const envs::EnvOptions& env, int episodes) {
  const auto spec = envs::make_env(env)->spec();
  std::mt19937_64 rng(20261218);
  const auto policy = [&](const double*, double* action) {
    for (int i = 0; i < spec.act_dim; ++i) {
      const auto k = static_cast<size_t>(i);
      // 53 random bits as a uniform number in [0, 1): the same on every standard library.
      const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      action[i] = spec.act_low[k] + u * (spec.act_high[k] - spec.act_low[k]);
    }
  };
  return agents::evaluate_policy(env, policy, episodes, 20261218).mean;
}

}  // namespace cdm::experiments::report
