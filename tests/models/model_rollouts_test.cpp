// Model rollouts: the buffer keeps the newest rows when resized; a model that predicts the reward
// supplies it to the buffer; a rollout ends at its termination; mixed batches hold the real share.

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

TEST(ModelRollouts, ARolloutStopsAtItsTerminationAndNoTerminatedStateIsContinued) {
  // Every start state is x = 3; the model steps x → x + 1 and terminates once x' > 6: each rollout
  // is 3 → 4 → 5 → 6 → 7, four rows of which the last is terminal, however long the horizon.
  data::ReplayBuffer real(1, 1, 16);
  for (int i = 0; i < 8; ++i) {
    const double o = 3, a = 0, n = 4;
    real.add(&o, &a, 0.0, &n, false);
  }
  models::ModelRollouts r(1, 1, 100);
  Rng rng(0);
  std::vector<int64_t> policy_rows;
  r.refresh(
      real, 5, 10,
      [&](const torch::Tensor& obs) {
        policy_rows.push_back(obs.size(0));
        return torch::zeros({obs.size(0), 1});
      },
      [](const torch::Tensor& obs, const torch::Tensor&) { return std::make_pair(obs + 1, obs.select(1, 0)); },
      [](const torch::Tensor& next) { return next.select(1, 0).gt(6); }, rng, torch::kCPU);
  EXPECT_EQ(policy_rows, (std::vector<int64_t>{5, 5, 5, 5}));  // nothing left after the fourth step
  const auto b = r.buffer().stored();
  ASSERT_EQ(b.size(), 20);
  EXPECT_TRUE(torch::equal(b.terminated, b.next_obs.select(1, 0).gt(6).to(torch::kFloat)));
  EXPECT_EQ(b.terminated.sum().item<float>(), 5.0f);
  EXPECT_LE(b.obs.max().item<float>(), 6.0f);  // no row starts from a terminated state
}

TEST(ModelRollouts, AMixedBatchHoldsTheRealShareOfRealRowsAndTheRestFromTheModel) {
  // Real rows have obs < 0, model rows obs > 0: the split is visible in the batch.
  data::ReplayBuffer real(1, 1, 64);
  for (int i = 0; i < 64; ++i) {
    const double o = -1 - i, a = 0, n = o;
    real.add(&o, &a, 0.0, &n, false);
  }
  models::ModelRollouts r(1, 1, 64);
  add_numbered(r, 1, 65);
  Rng rng(3);
  for (double ratio : {0.05, 0.25, 0.5}) {
    const auto batch = r.mixed_batch(real, 256, ratio, rng, torch::kCPU);
    ASSERT_EQ(batch.size(), 256);
    const auto n_real = batch.obs.lt(0).sum().item<int64_t>();
    EXPECT_EQ(n_real, std::llround(ratio * 256)) << "ratio " << ratio;
  }
  // Ratio 0: the model only; ratio 1: the real buffer only.
  EXPECT_EQ(r.mixed_batch(real, 100, 0.0, rng, torch::kCPU).obs.lt(0).sum().item<int64_t>(), 0);
  EXPECT_EQ(r.mixed_batch(real, 100, 1.0, rng, torch::kCPU).obs.lt(0).sum().item<int64_t>(), 100);
  // No model rows yet: real rows only.
  models::ModelRollouts empty(1, 1, 8);
  EXPECT_EQ(empty.mixed_batch(real, 50, 0.05, rng, torch::kCPU).obs.lt(0).sum().item<int64_t>(), 50);
}
