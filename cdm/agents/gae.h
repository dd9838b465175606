#pragma once
// Generalised advantage estimation (Schulman et al. 2016) over a rollout of T steps of N
// environments, with the two ends of an episode kept apart: a terminated step's successor has
// value 0, a truncated one (time limit, or the end of the rollout) bootstraps from V of its true
// next observation.

#include <torch/torch.h>

namespace cdm::agents {

// All inputs are [T, N] (any floating type, any device); flags are 0/1.
//   δ_t = r_t + γ·(1 − terminated_t)·next_value_t − value_t
//   A_t = δ_t + γλ·(1 − episode_end_t)·A_{t+1},  A_T = 0
// where next_value_t = V(s_{t+1}) of the step's own next observation (the final observation of a
// truncated episode, not the next episode's first) and episode_end_t = terminated_t or truncated_t.
// The last row is always treated as an episode end (the rollout stops there). Returns A [T, N] in
// float32 on the inputs' device.
torch::Tensor gae(const torch::Tensor& rewards, const torch::Tensor& values, const torch::Tensor& next_values,
                  const torch::Tensor& terminated, const torch::Tensor& episode_end, double gamma, double lambda);

}  // namespace cdm::agents
