#pragma once
// Evaluation of a deterministic policy on fresh, seeded environment instances: the part every
// runner (off-policy, on-policy) and planner shares.

#include <cstdint>
#include <functional>

#include "cdm/agents/algorithm.h"
#include "envs/env.h"

namespace cdm::agents {

// A policy writes the action (act_dim values, native units) for one observation.
using Policy = std::function<void(const double* obs, double* action)>;

// Returns (and, with env.cost, costs) of `policy` over `episodes` episodes of an environment made
// from `env` and seeded by `seed`; `episode_start` (if any) is called before each episode's first
// action. Fewer than one episode is a cdm::Error.
EvalResult evaluate_policy(const envs::EnvOptions& env, const Policy& policy, int episodes, uint64_t seed,
                           const std::function<void()>& episode_start = {});

}  // namespace cdm::agents
