#pragma once
// The environment interface shared by every task, real and simulated.
//
// An Env owns its full physical state and its own random stream. step_into() and
// reset_into() write the observation into a caller-provided buffer, so a collection
// loop can write straight into reused storage without allocating.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/types.h>

#include "cdm/core/bytes.h"
#include "cdm/core/config.h"

namespace cdm::envs {

// Static facts of an environment instance.
struct EnvSpec {
  std::string name;
  int obs_dim = 0;              // observation length
  int act_dim = 0;              // action length
  int state_dim = 0;            // full physical state length (qpos then qvel for MuJoCo)
  std::vector<double> act_low;  // action lower bounds (native units)
  std::vector<double> act_high; // action upper bounds (native units)
  int max_episode_steps = 0;    // time limit of one episode (0 = none)
  double dt = 0.0;              // seconds of simulated time per step
};

// Outcome of one step (the observation goes to the caller's buffer).
struct StepInfo {
  double reward = 0.0;
  bool terminated = false;  // the task ended (e.g. the pole fell)
  bool truncated = false;   // the time limit cut the episode
  double cost = 0.0;        // 1 when the step violated the constraint (env.cost), else 0
};

// An environment's optional constraint (env.cost): a step costs 1 when the bounded quantity after
// it exceeds the threshold.
struct ConstraintSpec {
  std::string quantity;    // what is bounded, for messages and documentation
  double threshold = 0.0;  // default threshold (env.cost_threshold = 0 keeps it)
};

// Convenience result of the allocating step() overload.
struct StepResult {
  std::vector<double> obs;
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
  double cost = 0.0;
};

// Options every environment understands (config section `env`).
// Fields are documented once, in visit() (`cdm config --markdown`).
struct EnvOptions : config::Section {
  std::string name = "pendulum";
  int max_episode_steps = 0;
  double reset_noise = 1.0;
  int version = 4;
  bool cost = false;
  double cost_threshold = 0.0;
  // Per-dimension standard deviation of Gaussian noise added to every observation the agent sees
  // (the ObservationNoise wrapper); empty = none. Not a config key: `cdm eval --obs-noise` sets it.
  std::vector<double> observation_noise;
  void visit(config::Visitor& v) override;
  void validate() const override;
};

class Env {
 public:
  virtual ~Env() = default;

  virtual const EnvSpec& spec() const = 0;
  // Seeds the environment's random stream (reset distribution).
  virtual void seed(uint64_t seed) = 0;
  // Samples a start state and writes its observation (obs_dim values).
  virtual void reset_into(double* obs) = 0;
  // Applies one action (act_dim values, native units) and writes the new observation.
  virtual StepInfo step_into(const double* action, double* obs) = 0;
  // Writes the observation of the current state.
  virtual void observe(double* obs) const = 0;
  // Full physical state (state_dim values).
  virtual std::vector<double> state() const = 0;
  // Sets the full physical state exactly; throws cdm::InputError on a wrong length
  // or a non-finite value.
  virtual void set_state(const std::vector<double>& state) = 0;

  // Batched reward of transitions (obs, act, next_obs): tensors [B, obs_dim],
  // [B, act_dim] (native units), [B, obs_dim]; returns [B]. Agrees with step().
  virtual torch::Tensor reward(const torch::Tensor& obs, const torch::Tensor& act,
                               const torch::Tensor& next_obs) const = 0;
  // Batched termination of next observations [B, obs_dim]; returns a bool [B].
  virtual torch::Tensor terminated(const torch::Tensor& next_obs) const = 0;

  // Steps taken since the last reset.
  virtual int elapsed_steps() const = 0;

  // Everything that decides what the environment does from here on, mid-episode included: the
  // physical state with whatever the simulator carries between steps (MuJoCo's whole mjData: the
  // solver's warm start, the kinematics of the last substep), step counters and random streams,
  // appended to `out`. restore() reads what snapshot() wrote for an environment of the same name
  // and options, after which it steps exactly as the original would; a record that does not fit
  // throws cdm::Error naming in.what().
  virtual void snapshot(ByteWriter& out) const = 0;
  virtual void restore(ByteReader& in) = 0;

  // The constraint this environment defines (an empty quantity: none).
  virtual ConstraintSpec constraint() const { return {}; }
  // The constrained quantity after the last step.
  virtual double constraint_value() const { return 0.0; }

  // Seeds, resets and returns the observation.
  std::vector<double> reset(uint64_t seed);
  // Resets with the current random stream and returns the observation.
  std::vector<double> reset();
  // Steps and returns the observation with the outcome; checks the action length.
  StepResult step(const std::vector<double>& action);
};

// Forwards everything to an inner environment; wrappers override what they change.
class EnvWrapper : public Env {
 public:
  explicit EnvWrapper(std::unique_ptr<Env> inner) : inner_(std::move(inner)) {}
  const EnvSpec& spec() const override { return inner_->spec(); }
  void seed(uint64_t s) override { inner_->seed(s); }
  void reset_into(double* obs) override { inner_->reset_into(obs); }
  StepInfo step_into(const double* action, double* obs) override { return inner_->step_into(action, obs); }
  void observe(double* obs) const override { inner_->observe(obs); }
  std::vector<double> state() const override { return inner_->state(); }
  void set_state(const std::vector<double>& s) override { inner_->set_state(s); }
  torch::Tensor reward(const torch::Tensor& o, const torch::Tensor& a, const torch::Tensor& n) const override {
    return inner_->reward(o, a, n);
  }
  torch::Tensor terminated(const torch::Tensor& n) const override { return inner_->terminated(n); }
  int elapsed_steps() const override { return inner_->elapsed_steps(); }
  void snapshot(ByteWriter& out) const override { inner_->snapshot(out); }
  void restore(ByteReader& in) override { inner_->restore(in); }
  ConstraintSpec constraint() const override { return inner_->constraint(); }
  double constraint_value() const override { return inner_->constraint_value(); }
  Env& inner() { return *inner_; }
  const Env& inner() const { return *inner_; }

  using Env::reset;
  using Env::step;

 protected:
  std::unique_ptr<Env> inner_;
};

// Checks a state vector's length and finiteness; throws cdm::InputError naming `env`.
void check_state(const std::string& env, const std::vector<double>& state, size_t expected);

// The snapshot of `env` as bytes, and its restoration from them (the whole record must be read:
// anything else throws cdm::Error naming `what`).
std::vector<uint8_t> snapshot_bytes(const Env& env);
void restore_bytes(Env& env, const std::vector<uint8_t>& bytes, const std::string& what);

}  // namespace cdm::envs
