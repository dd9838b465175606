#pragma once
// The part of every replay-buffer algorithm that meets the environment: warm-up with uniform
// actions, collection with the algorithm's (stochastic) policy into the replay buffer, episode
// bookkeeping, evaluation with its deterministic policy, NaN/Inf checks naming the iteration, and
// its own checkpoint state (replay buffer, random stream, counters).
//
// A time-limit truncation is stored as not terminal (the Bellman target bootstraps through it);
// a terminating step is stored as terminal.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <torch/torch.h>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/evaluation.h"
#include "cdm/agents/run_config.h"
#include "cdm/core/config.h"
#include "cdm/core/random.h"
#include "cdm/data/replay_buffer.h"
#include "envs/env.h"

namespace cdm::agents {

// When data is collected and when the learner updates (config section `schedule`): one iteration
// collects `iteration_steps` env steps with `updates_per_step` updates after each (once learning
// has started), then `policy_updates` more. Algorithms with more work per iteration extend it.
struct OffPolicySchedule : config::Section {
  int64_t warmup_steps = 1000;
  int64_t iteration_steps = 250;
  int updates_per_step = 10;
  int policy_updates = 0;
  int64_t replay_capacity = 1000000;
  void visit(config::Visitor& v) override;
};

class OffPolicyRunner {
 public:
  using Policy = agents::Policy;

  // Seeds LibTorch's generator with the run's seed (so that networks made after the runner are
  // initialised reproducibly), makes the environment through the registry and the replay buffer
  // (capacity min(replay_capacity, steps)), and resets the environment.
  OffPolicyRunner(const RunConfig& run, const OffPolicySchedule& schedule);

  // One env step: uniform random actions during the warm-up, `policy` after it (a non-finite action
  // is a DivergenceError naming the step and the iteration). Stores the transition; at the end of
  // an episode records its return and resets.
  envs::StepInfo collect_step(const Policy& policy);
  // One iteration's collection: up to iteration_steps env steps (never beyond the run's steps);
  // after each step, once the buffer holds at least `ready_at` transitions, calls `after_step`.
  // Returns true when the collection is complete. A stop request (cdm::StopSignals: SIGINT,
  // SIGTERM) ends it after the current step and its updates and returns false: the algorithm then
  // returns stop_iteration(its partial sums) from iterate(), the loop writes a checkpoint, and the
  // next iterate() — in this process or after load() — calls collect_iteration() again, which goes
  // on with the rest of the same iteration's steps.
  bool collect_iteration(const Policy& policy, int64_t ready_at, const std::function<void()>& after_step);
  // True while an iteration stopped part-way is being continued: its collection has begun, so the
  // work an algorithm does before collecting (a model fit) is done and its results are among
  // the kept sums.
  bool in_iteration() const { return iteration_collected_ > 0; }
  // The `n` sums stop_iteration() kept for the iteration in progress, or n zeros when none was
  // stopped; kept sums of another count are a cdm::Error (the checkpoint is not this algorithm's).
  std::vector<double> kept_sums(size_t n) const;
  // The IterationStats of an iteration stopped part-way (complete = false), keeping `sums` (the
  // algorithm's losses, counts and pre-collection results so far) with the checkpoint.
  IterationStats stop_iteration(std::vector<double> sums);
  // Mean return of the training episodes finished since the last call (NaN if none).
  double take_train_return();
  // Ends an iteration (counts it).
  void finish_iteration();

  // Returns of `deterministic` over `episodes` episodes of a fresh environment seeded by `seed`;
  // `episode_start` (if any) is called before each episode's first action.
  EvalResult evaluate(const Policy& deterministic, int episodes, uint64_t seed,
                      const std::function<void()>& episode_start = {}) const;

  // DivergenceError naming `what` and the current iteration when `value` is NaN or infinite.
  void check_finite(const char* what, double value) const;
  // DivergenceError naming `owner`, the parameter and the iteration when a parameter is not finite.
  void check_parameters(const char* owner, const torch::nn::Module& module) const;

  // The env step from which learning runs: after the warm-up, with at least `min_size` transitions.
  int64_t ready_at(int64_t min_size) const { return std::max(schedule_.warmup_steps, min_size); }

  int64_t env_steps() const { return env_steps_; }
  // Iterations finished so far.
  int64_t iteration() const { return iteration_; }
  int64_t total_steps() const { return total_steps_; }
  const envs::EnvSpec& spec() const { return env_->spec(); }
  envs::Env& env() { return *env_; }
  data::ReplayBuffer& replay() { return replay_; }
  const data::ReplayBuffer& replay() const { return replay_; }
  // The run's stream for the algorithm's own draws (batch indices, rollout start states).
  Rng& rng() { return rng_; }

  // Counters, random stream, replay buffer, the episode in progress (the environment's snapshot,
  // the current observation, the returns so far) and the iteration in progress (its steps so far
  // and kept sums): collection after load() goes on as it would have. A checkpoint without the
  // episode (written before it was stored) starts a new one.
  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  envs::EnvOptions env_options_;
  OffPolicySchedule schedule_;
  int64_t total_steps_;
  std::unique_ptr<envs::Env> env_;
  data::ReplayBuffer replay_;
  Rng rng_;
  std::vector<double> obs_, next_obs_, action_;
  double episode_return_ = 0.0, finished_return_sum_ = 0.0;
  int finished_episodes_ = 0;
  int64_t env_steps_ = 0, iteration_ = 0;
  int64_t iteration_collected_ = 0;  // env steps of the iteration in progress
  std::vector<double> kept_sums_;
};

}  // namespace cdm::agents
