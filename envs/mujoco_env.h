#pragma once
// MuJoCo environment base over the MuJoCo 2.2 C API, with Gymnasium's MujocoEnv
// semantics (ENV_SPEC.md section 3):
// - one compiled mjModel per model file, read-only and shared by every instance;
//   one mjData per instance;
// - step: the raw action is written to ctrl (MuJoCo clamps it to ctrlrange), then
//   frame_skip calls of mj_step; the observation and the reward are read from the
//   data as the last mj_step left it (xpos is one substep stale, as in Gymnasium);
// - reset: mj_resetData, the task's qpos/qvel sample, then mj_forward;
// - set_state: qpos then qvel, then mj_forward.
// MuJoCo errors (mju_error) become cdm::Error exceptions carrying MuJoCo's message;
// MuJoCo warnings (bad qpos/qvel/qacc/ctrl, full contact or constraint buffers) are
// checked after every step, reset and set_state and also become cdm::Error. The
// process is never exited by MuJoCo. After such an exception the instance must be
// reset or given a state with set_state() before it is stepped again.

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "cdm/core/random.h"
#include "envs/env.h"

namespace cdm::envs {

// A compiled model, read-only and shared between instances.
using MjModelPtr = std::shared_ptr<const mjModel>;

// Deleter of an owned mjData.
struct MjDataDeleter {
  void operator()(mjData* d) const noexcept { mj_deleteData(d); }
};
// An owned mjData.
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

// Installs the process-wide MuJoCo handlers: errors throw cdm::Error with MuJoCo's
// message, warnings are kept from MuJoCo's log file (they are reported through the
// warning counters, see check_mj_warnings). Idempotent and thread-safe; every
// function below calls it.
void install_mujoco_handlers();

// Compiles an MJCF document given as text; `name` names it in messages. Throws
// cdm::Error with MuJoCo's parser or compiler message. A compiler warning is stored
// in *warning when given (empty if none). MuJoCo's compiler swaps the process-wide
// handlers while it runs, so models are best compiled before other threads step.
MjModelPtr compile_mjcf(const std::string& xml, const std::string& name, std::string* warning = nullptr);

// Names of the MJCF models embedded in the binary at build time (envs/assets/*.xml
// without the extension), sorted.
std::vector<std::string> embedded_model_names();
// The text of an embedded model; throws cdm::Error for an unknown name.
const std::string& embedded_model_xml(const std::string& name);
// The compiled embedded model, compiled once per process and shared.
MjModelPtr embedded_model(const std::string& name);

// A fresh mjData for `model`.
MjDataPtr make_mj_data(const mjModel* model);

// Number of MuJoCo warnings recorded in `d` since its last reset (all kinds).
int mj_warning_count(const mjData* d);
// Throws cdm::Error, prefixed by `context`, naming each MuJoCo warning recorded in
// `d` with MuJoCo's text; clears the counters first so the error is reported once.
void check_mj_warnings(mjData* d, const std::string& context);

// The common part of the MuJoCo tasks. A task provides the observation, the step's
// reward and termination, the reset distribution and the batched reward functions.
class MujocoEnv : public Env {
 public:
  const EnvSpec& spec() const override { return spec_; }
  void seed(uint64_t s) override { rng_.seed_with(s); }
  // mj_resetData, reset_model(), mj_forward; writes the observation.
  void reset_into(double* obs) override;
  // qpos (nq values) then qvel (nv values).
  std::vector<double> state() const override;
  // Writes qpos then qvel (nq + nv finite values) and calls mj_forward; throws
  // cdm::InputError on a wrong length or a non-finite value, cdm::Error if MuJoCo
  // rejects the state (a warning during mj_forward).
  void set_state(const std::vector<double>& state) override;
  int elapsed_steps() const override { return steps_; }
  // The whole mjData (its info header and main buffer: state, warm start, controls, the last
  // substep's kinematics, contacts), the step counter, the fault flag and the reset stream.
  void snapshot(ByteWriter& out) const override;
  // Throws cdm::Error when the record's mjData sizes are not this model's.
  void restore(ByteReader& in) override;

  // The shared compiled model.
  const mjModel* model() const { return model_.get(); }
  const MjModelPtr& shared_model() const { return model_; }
  // This instance's simulation data.
  const mjData* data() const { return data_.get(); }
  // Physics steps per environment step.
  int frame_skip() const { return frame_skip_; }
  // Gymnasium version semantics (4 or 5).
  int version() const { return version_; }

 protected:
  // `obs_dim` and `max_episode_steps` complete the spec; the action bounds come from
  // actuator_ctrlrange, dt = timestep × frame_skip. Throws cdm::ConfigError for a
  // version other than 4 or 5.
  MujocoEnv(MjModelPtr model, std::string name, int frame_skip, int obs_dim, int max_episode_steps,
            const EnvOptions& options);

  // Checks the action (act_dim finite values, cdm::InputError otherwise), writes it
  // unclipped to ctrl, runs frame_skip mj_step calls and checks MuJoCo's warnings.
  void do_simulation(const double* action);
  // Writes the start state into data()->qpos/qvel, which hold qpos0 and zeros.
  virtual void reset_model() = 0;

  mjData* mutable_data() { return data_.get(); }
  Rng& rng() { return rng_; }
  // Scale of the reset distribution's width (EnvOptions::reset_noise).
  double reset_noise() const { return reset_noise_; }
  // Id of a body by name; throws cdm::Error when the model has no such body.
  int body_id(const char* name) const;
  // a0² + a1² + … in index order.
  static double sum_squares(const double* a, int n);
  // Same over the columns of a [B, n] tensor, in column order; returns [B].
  static torch::Tensor sum_squares(const torch::Tensor& a);

  EnvSpec spec_;
  int steps_ = 0;

 private:
  MjModelPtr model_;
  MjDataPtr data_;
  int frame_skip_;
  int version_;
  double reset_noise_;
  bool faulted_ = false;  // a MuJoCo error or warning interrupted the simulation
  Rng rng_;
};

// The MuJoCo task inside `env` (looking through wrappers), or nullptr.
const MujocoEnv* find_mujoco_env(const Env& env);

}  // namespace cdm::envs
