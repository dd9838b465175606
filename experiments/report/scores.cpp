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

std::optional<double> maximum_return(const envs::EnvOptions& env) {
  if (env.name == "cartpole_continuous") return env.max_episode_steps > 0 ? env.max_episode_steps : 200.0;
  return std::nullopt;
}

std::vector<PublishedPoint> published_points(const std::string& env) {
  // TD3's own learning curves (sfujim/TD3 learning_curves/<Env>/TD3_<Env>-v1_<seed>.npy: the paper's
  // runs, 10 seeds, an evaluation of 10 episodes every 5,000 steps; Gym's -v1 tasks on mujoco-py),
  // mean and standard deviation over the seeds at the evaluation after that many steps.
  const std::string td3 = "TD3 (Fujimoto et al. 2018), sfujim/TD3 learning_curves, 10 seeds, -v1 task";
  if (env == "half_cheetah") {
    return {{"td3", 20000, 476.2, 596.9, td3}, {"td3", 30000, 1979.3, 299.1, td3},
            {"td3", 50000, 3352.2, 851.4, td3}, {"td3", 100000, 5513.5, 553.7, td3}};
  }
  if (env == "reacher") {
    return {{"td3", 20000, -4.8, 0.2, td3}, {"td3", 30000, -4.7, 0.5, td3}, {"td3", 100000, -4.6, 0.4, td3}};
  }
  return {};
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
