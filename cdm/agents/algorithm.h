#pragma once
// The interface the training loop drives. CDM, SAC and every baseline implement it; the loop
// (experiments/run.cpp), the benchmarks and the tests know them only through this interface and
// the registry (experiments/algorithms.h).
//
// A run: iterate() until env_steps() reaches the run's steps; every few iterations evaluate() the
// deterministic policy, pass the result to after_evaluation() and write a checkpoint
// (save_checkpoint()). Each iteration's statistics are named columns: metrics.csv holds the common
// columns (iteration, env_steps, wall_s, eval_return, eval_return_std, train_return) followed by
// stat_columns().

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "cdm/contraction/displacement.h"
#include "cdm/core/error.h"
#include "envs/env.h"

namespace cdm::agents {

// Returns of the deterministic policy, and its costs when the environment's constraint is on.
struct EvalResult {
  double mean = 0.0;
  double std = 0.0;
  std::vector<double> returns;
  double cost = 0.0;           // mean cost per episode (0 without env.cost)
  std::vector<double> costs;   // cost of each episode
};

// The closed loop of a trained algorithm as `cdm certify` examines it (contraction/certificate.h):
// the deterministic policy and, where the algorithm has them, its learned model and metric.
struct ClosedLoopView {
  contraction::Controller policy;                 // obs [B, n] → deterministic actions [B, m], native units
  contraction::ControllerTangent policy_tangent;  // forward mode (may be empty)
  contraction::Dynamics model;                    // combined model's next states [1, B, n]; empty: no model
  contraction::DynamicsTangent model_tangent;     // forward mode (may be empty)
  std::function<torch::Tensor(const torch::Tensor&)> metric;  // M(x) [B, n, n]; empty: Euclidean, M = I
  double alpha = 0.95;                            // the contraction rate it was trained for (CDM's default)
  torch::Tensor states;                           // the observations it trained on (replay buffer), [N, n]
};

// What one iteration measured.
struct IterationStats {
  int64_t iteration = 0;   // 1-based number of the iteration just finished
  int64_t env_steps = 0;   // env steps after it
  double train_return = 0.0;  // mean return of the training episodes finished in it (NaN if none)
  // The algorithm's own columns, in the order of Algorithm::stat_columns(); NaN where a quantity
  // was not computed in this iteration.
  std::vector<std::pair<std::string, double>> values;
  // False when a stop request ended the iteration part-way through its collection
  // (OffPolicyRunner::collect_iteration): no statistics yet; a checkpoint written now holds the
  // iteration in progress, and the next iterate() finishes it.
  bool complete = true;

  // The value of column `name`; throws cdm::Error when there is none.
  double value(const std::string& name) const;
};

// Thrown when a loss or a parameter is not finite; names the quantity and the iteration.
class DivergenceError : public Error {
 public:
  using Error::Error;
};

class Algorithm {
 public:
  virtual ~Algorithm() = default;

  // The registry name (`cdm`, `sac`, ...).
  virtual std::string name() const = 0;
  virtual const envs::EnvSpec& env_spec() const = 0;
  // Names of the per-iteration statistics, fixed for the algorithm and its config.
  virtual std::vector<std::string> stat_columns() const = 0;

  // One iteration: collect experience and learn from it. While a cdm::StopSignals is asked to
  // stop, the replay-buffer algorithms end the collection after the current env step and return
  // an incomplete IterationStats (iteration() unchanged); the on-policy ones finish the iteration.
  virtual IterationStats iterate() = 0;
  // Mean ± std return of the deterministic policy over `episodes` episodes of an environment
  // instance of its own, seeded by `seed`. Changes no training state.
  virtual EvalResult evaluate(int episodes, uint64_t seed) = 0;
  // Called after each evaluation of the training loop (CDM adapts β_stab to the return).
  virtual void after_evaluation(const EvalResult& result) {}
  // The closed loop for certificates and noise studies; algorithms without a deterministic policy
  // over a replay buffer throw cdm::Error saying so.
  virtual ClosedLoopView closed_loop_view();

  virtual int64_t env_steps() const = 0;
  virtual int64_t iteration() const = 0;

  // Environment, algorithm and network sizes: a checkpoint is loaded only into an algorithm with
  // the same fingerprint.
  virtual std::string fingerprint() const = 0;
  // Every piece of training state (networks, optimisers, buffers, own random streams, counters).
  virtual void save(torch::serialize::OutputArchive& archive) const = 0;
  // Reads what save() wrote. A malformed archive throws cdm::Error; one that turns out incomplete
  // part-way may leave the algorithm unusable.
  virtual void load(torch::serialize::InputArchive& archive) = 0;
};

// The checkpoint envelope: the algorithm's fingerprint, LibTorch's generator state and the
// algorithm's archive, framed with its length and CRC-32 (core/checksummed_file.h) and written
// atomically (a process killed at any moment, or a full disk, leaves the previous checkpoint
// loadable; a failed write throws cdm::Error naming the file).
void save_checkpoint(const Algorithm& algorithm, const std::string& path);
// Loads a checkpoint written by save_checkpoint(). A missing or unreadable file, a damaged one (its
// checksum or length does not match), or one whose fingerprint differs from the algorithm's
// (another environment, algorithm or network size) throws cdm::InputError naming the file before
// anything changes; an archive found incomplete part-way also throws, and the algorithm must not be
// used afterwards. Checkpoints written before the frame existed (a bare archive) still load. The
// tensors are read onto the CPU and copied onto the algorithm's device: a checkpoint written on a GPU
// loads into an algorithm on the CPU and the other way round.
void load_checkpoint(Algorithm& algorithm, const std::string& path);

}  // namespace cdm::agents
