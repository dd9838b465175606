#pragma once
// The runners' state in checkpoints: random streams, environment snapshots and plain values as
// tensors of a torch archive, each read back with a check that names what was malformed.

#include <string>
#include <vector>

#include <torch/types.h>

#include "cdm/core/random.h"
#include "envs/env.h"

namespace cdm::agents {

// Random-generator state <-> a [6] int64 tensor, for checkpoints.
torch::Tensor rng_state_to_tensor(const Rng::State& s);
Rng::State rng_state_from_tensor(const torch::Tensor& t);

// An environment's snapshot (envs::snapshot_bytes) <-> a uint8 tensor, for checkpoints; restoring
// throws cdm::Error naming `what` when the record does not fit the environment.
torch::Tensor env_snapshot_tensor(const envs::Env& env);
void restore_env_snapshot(envs::Env& env, const torch::Tensor& snapshot, const std::string& what);
// Doubles <-> a float64 tensor of them; a tensor of another length throws cdm::Error naming `what`.
torch::Tensor doubles_tensor(const std::vector<double>& values);
std::vector<double> doubles_from_tensor(const torch::Tensor& t, size_t expected, const std::string& what);
// A count stored among such doubles; one that is not a whole number in [0, 2^31) throws cdm::Error
// naming `what`.
int count_from_double(double value, const std::string& what);

}  // namespace cdm::agents
