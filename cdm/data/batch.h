#pragma once
// A minibatch of transitions, as tensors on one device.

#include <torch/torch.h>

namespace cdm::data {

// Transitions (s, a, r, s', terminated). Shapes [B, n], [B, m], [B], [B, n], [B] (float 0/1).
struct Batch {
  torch::Tensor obs;
  torch::Tensor act;
  torch::Tensor reward;
  torch::Tensor next_obs;
  torch::Tensor terminated;

  int64_t size() const { return obs.defined() ? obs.size(0) : 0; }
  // Row-wise concatenation of two batches (e.g. model rollouts and real data).
  static Batch cat(const Batch& a, const Batch& b) {
    return {torch::cat({a.obs, b.obs}), torch::cat({a.act, b.act}), torch::cat({a.reward, b.reward}),
            torch::cat({a.next_obs, b.next_obs}), torch::cat({a.terminated, b.terminated})};
  }
};

}  // namespace cdm::data
