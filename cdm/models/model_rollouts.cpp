#include "cdm/models/model_rollouts.h"

#include <cmath>

namespace cdm::models {

ModelRollouts::ModelRollouts(int64_t obs_dim, int64_t act_dim, int64_t capacity)
    : buffer_(obs_dim, act_dim, std::max<int64_t>(1, capacity)) {}

void ModelRollouts::refresh(const data::ReplayBuffer& real, int64_t starts, int horizon, const RolloutPolicy& policy,
                            const RolloutModel& model, const RewardFunction& reward,
                            const TerminationFunction& terminated, Rng& rng, const torch::Device& device) {
  refresh(
      real, starts, horizon, policy,
      [&](const torch::Tensor& obs, const torch::Tensor& act) {
        auto next = model(obs, act);
        auto r = reward(obs, act, next);
        return std::make_pair(std::move(next), std::move(r));
      },
      terminated, rng, device);
}

void ModelRollouts::refresh(const data::ReplayBuffer& real, int64_t starts, int horizon, const RolloutPolicy& policy,
                            const RolloutStep& step, const TerminationFunction& terminated, Rng& rng,
                            const torch::Device& device) {
  if (starts <= 0 || real.empty()) return;
  torch::NoGradGuard no_grad;
  auto state = real.sample(starts, rng, device).obs;
  for (int h = 0; h < horizon && state.size(0) > 0; ++h) {
    const auto act = policy(state);
    const auto [next, r] = step(state, act);
    const auto done = terminated(next);
    buffer_.add_batch(state, act, r, next, done);
    state = next.index({done.logical_not()});
  }
}

void ModelRollouts::resize(int64_t capacity) {
  capacity = std::max<int64_t>(1, capacity);
  if (capacity == buffer_.capacity()) return;
  data::ReplayBuffer resized(buffer_.obs_dim(), buffer_.act_dim(), capacity);
  if (!buffer_.empty()) {
    // Rows in the order they were written (oldest first), the newest `capacity` of them.
    const int64_t n = buffer_.size(), keep = std::min(n, capacity);
    const int64_t oldest = buffer_.full() ? buffer_.position() : 0;
    const auto order = torch::remainder(torch::arange(n - keep, n, torch::kLong) + oldest, n);
    resized.add_batch(buffer_.gather(order));
  }
  buffer_ = std::move(resized);
}

data::Batch ModelRollouts::mixed_batch(const data::ReplayBuffer& real, int64_t batch_size, double real_ratio,
                                       Rng& rng, const torch::Device& device) const {
  if (buffer_.empty()) return real.sample(batch_size, rng, device);
  const auto n_real = static_cast<int64_t>(std::llround(real_ratio * static_cast<double>(batch_size)));
  if (n_real >= batch_size) return real.sample(batch_size, rng, device);
  if (n_real <= 0) return buffer_.sample(batch_size, rng, device);
  // Model rows are drawn before real rows.
  auto model_rows = buffer_.sample(batch_size - n_real, rng, device);
  auto real_rows = real.sample(n_real, rng, device);
  return data::Batch::cat(real_rows, model_rows);
}

}  // namespace cdm::models
