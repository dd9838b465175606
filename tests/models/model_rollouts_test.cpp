// Model rollouts: the buffer keeps the newest rows when resized; a model that predicts the reward
// supplies it to the buffer.

#include <gtest/gtest.h>

#include "cdm/core/random.h"
#include "cdm/models/model_rollouts.h"

using namespace cdm;

namespace {

// Adds rows whose observation is their insertion number.
void add_numbered(models::ModelRollouts& r, int from, int to) {
  for (int i = from; i < to; ++i) {
    const auto x = torch::full({1, 1}, static_cast<float>(i));
    r.buffer().add_batch(x, x, torch::zeros({1}), x, torch::zeros({1}, torch::kBool));
  }
}

std::vector<float> observations(const data::ReplayBuffer& b) {
  const auto obs = b.stored().obs.reshape({-1}).contiguous();
  return {obs.data_ptr<float>(), obs.data_ptr<float>() + obs.numel()};
}

}  // namespace

TEST(ModelRollouts, ResizeKeepsTheNewestRowsInOrder) {
  models::ModelRollouts r(1, 1, 6);
  add_numbered(r, 0, 10);  // the ring holds 4..9, wrapped
  r.resize(4);
  EXPECT_EQ(r.buffer().capacity(), 4);
  EXPECT_EQ(observations(r.buffer()), (std::vector<float>{6, 7, 8, 9}));
  r.resize(8);
  add_numbered(r, 10, 12);
  EXPECT_EQ(observations(r.buffer()), (std::vector<float>{6, 7, 8, 9, 10, 11}));
  models::ModelRollouts empty(1, 1, 3);
  empty.resize(5);
  EXPECT_TRUE(empty.buffer().empty());
}

TEST(ModelRollouts, ARewardPredictingModelFillsTheBufferWithItsRewards) {
  data::ReplayBuffer real(1, 1, 16);
  for (int i = 0; i < 8; ++i) {
    const double o = i, a = 0, n = i + 1;
    real.add(&o, &a, 0.0, &n, false);
  }
  models::ModelRollouts r(1, 1, 100);
  Rng rng(0);
  r.refresh(
      real, 5, 3, [](const torch::Tensor& obs) { return torch::zeros({obs.size(0), 1}); },
      [](const torch::Tensor& obs, const torch::Tensor&) {
        return std::make_pair(obs + 1, obs.select(1, 0) * 10);  // reward = 10 · x
      },
      [](const torch::Tensor& next) { return next.select(1, 0).gt(100); }, rng, torch::kCPU);
  const auto b = r.buffer().stored();
  ASSERT_EQ(b.size(), 15);
  EXPECT_TRUE(torch::allclose(b.reward, b.obs.select(1, 0) * 10));
  EXPECT_TRUE(torch::allclose(b.next_obs, b.obs + 1));
}
