#pragma once
// The two fixed points of a normalised score per environment: the return of a uniformly random
// policy (score 0) and a reference return (score 1).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "envs/registry.h"

namespace cdm::experiments::report {

struct ReferenceScore {
  double value = 0.0;
  std::string source;  // where the value comes from, for the report
};

// The reference return of a built-in environment: the paper's Table 4 CDM score (its Pendulum and
// Reacher entries are costs, so their negatives), or the environment's maximum return where that
// is lower (CartPole: 200 per 200-step trial). None for other environments.
std::optional<ReferenceScore> reference_score(const std::string& env);

// The largest return an episode of `env` can earn, where it is bounded and known: CartPole's one
// per step over its time limit (200 unless env.max_episode_steps sets another). None elsewhere.
std::optional<double> maximum_return(const envs::EnvOptions& env);

// A published learning-curve point: `algo`'s mean evaluation return after `env_steps` env steps.
struct PublishedPoint {
  std::string algo;
  int64_t env_steps = 0;
  double value = 0.0;
  double std = 0.0;    // over the source's seeds
  std::string source;
};
// The published points of a built-in environment (none for others), by env steps.
std::vector<PublishedPoint> published_points(const std::string& env);

// Mean return of uniformly random actions over `episodes` episodes of `env`, from a fixed seed.
double random_policy_return(const envs::EnvOptions& env, int episodes = 20);

}  // namespace cdm::experiments::report
