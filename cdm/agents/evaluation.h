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

// Watches the episodes of evaluate_policy() on the thread where it is installed (see
// ScopedEvaluationObserver): what `cdm render` and `eval.video_every` film. It reads the environment
// and changes nothing, so an observed evaluation returns what an unobserved one does.
class EvaluationObserver {
 public:
  virtual ~EvaluationObserver() = default;
  // After the reset of episode `episode` (0-based), before its first action.
  virtual void episode_start(int episode, const envs::Env& env) = 0;
  // After step `step` (1-based) of the episode, with the return so far.
  virtual void step(int episode, int step, const envs::Env& env, const envs::StepInfo& info, double episode_return) = 0;
  // After the episode's last step.
  virtual void episode_end(int episode, int steps, double episode_return) = 0;
};

// Installs `observer` for the evaluations run on this thread while it lives (nullptr: none); the
// previous one comes back when it ends.
class ScopedEvaluationObserver {
 public:
  explicit ScopedEvaluationObserver(EvaluationObserver* observer);
  ~ScopedEvaluationObserver();
  ScopedEvaluationObserver(const ScopedEvaluationObserver&) = delete;
  ScopedEvaluationObserver& operator=(const ScopedEvaluationObserver&) = delete;

 private:
  EvaluationObserver* previous_;
};

// Returns (and, with env.cost, costs) of `policy` over `episodes` episodes of an environment made
// from `env` and seeded by `seed`; `episode_start` (if any) is called before each episode's first
// action. Fewer than one episode is a cdm::Error.
EvalResult evaluate_policy(const envs::EnvOptions& env, const Policy& policy, int episodes, uint64_t seed,
                           const std::function<void()>& episode_start = {});

}  // namespace cdm::agents
