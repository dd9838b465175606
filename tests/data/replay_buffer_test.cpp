#include "cdm/data/replay_buffer.h"

#include <cmath>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "tests/support/temp_dir.h"

namespace cdm::data {
namespace {

constexpr int64_t kObs = 3, kAct = 2;

// Transition i: obs = (i, i+0.5, −i), act = (0.1 i, −0.1 i), reward = 10 i, next_obs = obs + 1,
// terminated when i is a multiple of 4.
struct Transition {
  std::vector<double> obs, act, next_obs;
  double reward;
  bool terminated;
};
Transition transition(int i) {
  const double x = i;
  return {{x, x + 0.5, -x}, {0.1 * x, -0.1 * x}, {x + 1, x + 1.5, 1 - x}, 10 * x, i % 4 == 0};
}
void add(ReplayBuffer& buf, int i) {
  const auto t = transition(i);
  buf.add(t.obs.data(), t.act.data(), t.reward, t.next_obs.data(), t.terminated);
}
// Which transition a stored row holds (from its reward).
int id_of(const Batch& b, int64_t row) { return static_cast<int>(std::lround(b.reward[row].item<double>() / 10)); }

void expect_row(const Batch& b, int64_t row, int i) {
  const auto t = transition(i);
  for (int64_t j = 0; j < kObs; ++j) {
    EXPECT_EQ(b.obs[row][j].item<float>(), static_cast<float>(t.obs[j]));
    EXPECT_EQ(b.next_obs[row][j].item<float>(), static_cast<float>(t.next_obs[j]));
  }
  for (int64_t j = 0; j < kAct; ++j) EXPECT_EQ(b.act[row][j].item<float>(), static_cast<float>(t.act[j]));
  EXPECT_EQ(b.reward[row].item<float>(), static_cast<float>(t.reward));
  EXPECT_EQ(b.terminated[row].item<float>(), t.terminated ? 1.0f : 0.0f);
}

TEST(ReplayBuffer, StoresTransitionsAsFloat32) {
  ReplayBuffer buf(kObs, kAct, 10);
  EXPECT_TRUE(buf.empty());
  for (int i = 0; i < 3; ++i) add(buf, i);
  EXPECT_EQ(buf.size(), 3);
  EXPECT_EQ(buf.position(), 3);
  const auto s = buf.stored();
  ASSERT_EQ(s.size(), 3);
  EXPECT_EQ(s.obs.scalar_type(), torch::kFloat);
  EXPECT_TRUE(s.obs.is_contiguous());
  for (int i = 0; i < 3; ++i) expect_row(s, i, i);
  EXPECT_EQ(ReplayBuffer(kObs, kAct).capacity(), 1'000'000);
}

TEST(ReplayBuffer, RingOverwritesTheOldest) {
  ReplayBuffer buf(kObs, kAct, 5);
  for (int i = 0; i < 8; ++i) add(buf, i);
  EXPECT_TRUE(buf.full());
  EXPECT_EQ(buf.size(), 5);
  EXPECT_EQ(buf.position(), 3);
  const auto s = buf.stored();
  // Rows 0..2 hold transitions 5..7; rows 3..4 still hold 3 and 4.
  const int expected[] = {5, 6, 7, 3, 4};
  for (int r = 0; r < 5; ++r) expect_row(s, r, expected[r]);
}

TEST(ReplayBuffer, BatchInsertMatchesSingleInserts) {
  ReplayBuffer single(kObs, kAct, 7), batched(kObs, kAct, 7);
  for (int i = 0; i < 30; ++i) add(single, i);
  // Batches of 4, 6 (wraps), 1, 19 (larger than the capacity).
  ReplayBuffer staging(kObs, kAct, 30);
  for (int i = 0; i < 30; ++i) add(staging, i);
  const auto all = staging.stored();
  int64_t from = 0;
  for (const int64_t n : {4, 6, 1, 19}) {
    batched.add_batch(all.obs.narrow(0, from, n), all.act.narrow(0, from, n), all.reward.narrow(0, from, n),
                      all.next_obs.narrow(0, from, n), all.terminated.narrow(0, from, n) > 0.5);
    from += n;
  }
  EXPECT_EQ(batched.size(), single.size());
  EXPECT_EQ(batched.position(), single.position());
  const auto a = single.stored(), b = batched.stored();
  EXPECT_TRUE(torch::equal(a.obs, b.obs));
  EXPECT_TRUE(torch::equal(a.act, b.act));
  EXPECT_TRUE(torch::equal(a.reward, b.reward));
  EXPECT_TRUE(torch::equal(a.next_obs, b.next_obs));
  EXPECT_TRUE(torch::equal(a.terminated, b.terminated));
}

TEST(ReplayBuffer, BadBatchShapesThrow) {
  ReplayBuffer buf(kObs, kAct, 7);
  const auto o = torch::zeros({4, kObs}), a = torch::zeros({4, kAct}), r = torch::zeros({4});
  EXPECT_THROW(buf.add_batch(o, torch::zeros({4, kAct + 1}), r, o, r), Error);
  EXPECT_THROW(buf.add_batch(o, a, torch::zeros({3}), o, r), Error);
  EXPECT_THROW(buf.add_batch(o, a, r, torch::zeros({4, kObs, 1}), r), Error);
  EXPECT_EQ(buf.size(), 0);
  EXPECT_THROW(ReplayBuffer(0, 1, 5), Error);
}

TEST(ReplayBuffer, SamplingIsUniformAndGathersTheRightRows) {
  ReplayBuffer buf(kObs, kAct, 10);
  for (int i = 0; i < 13; ++i) add(buf, i);  // wrapped: stored ids 10, 11, 12, 3, ..., 9
  Rng rng(42);
  const int64_t n = 100000;
  const auto idx = buf.sample_indices(n, rng);
  const auto counts = torch::bincount(idx, {}, 10);
  // Binomial(n, 0.1): σ ≈ 95; 5σ bounds.
  for (int64_t k = 0; k < 10; ++k) EXPECT_NEAR(counts[k].item<double>(), n / 10.0, 475.0) << "row " << k;

  Rng a(7), b(7);
  const auto batch = buf.sample(64, a);
  const auto rows = buf.sample_indices(64, b);
  const auto stored = buf.stored();
  ASSERT_EQ(batch.obs.sizes(), (std::vector<int64_t>{64, kObs}));
  ASSERT_EQ(batch.reward.sizes(), (std::vector<int64_t>{64}));
  for (int64_t i = 0; i < 64; ++i) expect_row(batch, i, id_of(stored, rows[i].item<int64_t>()));
}

TEST(ReplayBuffer, SameRngStateSameBatch) {
  ReplayBuffer buf(kObs, kAct, 100);
  for (int i = 0; i < 50; ++i) add(buf, i);
  Rng rng(3);
  const auto state = rng.state();
  const auto first = buf.sample(32, rng);
  rng.set_state(state);
  const auto again = buf.sample(32, rng);
  EXPECT_TRUE(torch::equal(first.obs, again.obs));
  EXPECT_TRUE(torch::equal(first.terminated, again.terminated));
  EXPECT_FALSE(torch::equal(first.obs, buf.sample(32, rng).obs));
}

TEST(ReplayBuffer, BootstrapDrawsIndependentlyPerMember) {
  ReplayBuffer buf(kObs, kAct, 1000);
  for (int i = 0; i < 1000; ++i) add(buf, i);
  Rng rng(11), ref(11);
  const auto b = buf.sample_bootstrap(5, 256, rng);
  EXPECT_EQ(b.obs.sizes(), (std::vector<int64_t>{5, 256, kObs}));
  EXPECT_EQ(b.act.sizes(), (std::vector<int64_t>{5, 256, kAct}));
  EXPECT_EQ(b.reward.sizes(), (std::vector<int64_t>{5, 256}));
  EXPECT_EQ(b.terminated.sizes(), (std::vector<int64_t>{5, 256}));
  const auto idx = buf.sample_bootstrap_indices(5, 256, ref);
  // Member k's batch is the k-th block of draws from the stream.
  for (int64_t k = 0; k < 5; ++k) {
    for (int64_t i = 0; i < 256; i += 37) {
      EXPECT_EQ(b.reward[k][i].item<float>(), 10.0f * static_cast<float>(idx[k][i].item<int64_t>()));
    }
  }
  for (int64_t k = 1; k < 5; ++k) EXPECT_FALSE(torch::equal(idx[0], idx[k]));
}

TEST(ReplayBuffer, EmptySampleAndBadIndicesThrow) {
  ReplayBuffer buf(kObs, kAct, 10);
  Rng rng(0);
  EXPECT_THROW(buf.sample(4, rng), Error);
  add(buf, 0);
  add(buf, 1);
  EXPECT_THROW(buf.gather(torch::tensor({0, 2}, torch::kLong)), Error);
  EXPECT_THROW(buf.gather(torch::tensor({0, -1}, torch::kLong)), Error);
  EXPECT_THROW(buf.gather(torch::tensor({0.0, 1.0})), Error);
  EXPECT_THROW(buf.sample(0, rng), Error);
}

TEST(ReplayBuffer, SaveLoadRoundTripIsBitwise) {
  cdm::test::TempDir dir;
  ReplayBuffer buf(kObs, kAct, 16);
  for (int i = 0; i < 21; ++i) add(buf, i);
  const auto path = (dir.path() / "replay.pt").string();
  buf.save(path);

  ReplayBuffer loaded(kObs, kAct, 16);
  add(loaded, 99);
  loaded.load(path);
  EXPECT_EQ(loaded.size(), buf.size());
  EXPECT_EQ(loaded.position(), buf.position());
  const auto a = buf.stored(), b = loaded.stored();
  EXPECT_TRUE(torch::equal(a.obs, b.obs));
  EXPECT_TRUE(torch::equal(a.act, b.act));
  EXPECT_TRUE(torch::equal(a.reward, b.reward));
  EXPECT_TRUE(torch::equal(a.next_obs, b.next_obs));
  EXPECT_TRUE(torch::equal(a.terminated, b.terminated));
  // The next insert goes to the same row in both.
  add(buf, 21);
  add(loaded, 21);
  EXPECT_TRUE(torch::equal(buf.stored().obs, loaded.stored().obs));
  Rng r1(5), r2(5);
  EXPECT_TRUE(torch::equal(buf.sample(8, r1).next_obs, loaded.sample(8, r2).next_obs));
}

TEST(ReplayBuffer, LoadIntoAnotherCapacityKeepsInsertionOrder) {
  ReplayBuffer buf(kObs, kAct, 6);
  for (int i = 0; i < 9; ++i) add(buf, i);  // holds 3..8, oldest (3) at row 3
  torch::serialize::OutputArchive out;
  buf.save(out);
  std::stringstream stream;
  out.save_to(stream);
  torch::serialize::InputArchive in;
  in.load_from(stream);

  ReplayBuffer larger(kObs, kAct, 10);
  larger.load(in);
  ASSERT_EQ(larger.size(), 6);
  EXPECT_EQ(larger.position(), 6);
  for (int r = 0; r < 6; ++r) expect_row(larger.stored(), r, 3 + r);

  ReplayBuffer smaller(kObs, kAct, 4);
  smaller.load(in);
  ASSERT_EQ(smaller.size(), 4);
  EXPECT_EQ(smaller.position(), 0);
  for (int r = 0; r < 4; ++r) expect_row(smaller.stored(), r, 5 + r);
}

TEST(ReplayBuffer, LoadOfOtherDimsIsAClearError) {
  cdm::test::TempDir dir;
  ReplayBuffer buf(kObs, kAct, 8);
  for (int i = 0; i < 5; ++i) add(buf, i);
  const auto path = (dir.path() / "replay.pt").string();
  buf.save(path);

  ReplayBuffer other(kObs + 1, kAct, 8);
  const double o4[4] = {1, 2, 3, 4}, a2[2] = {0, 0};
  other.add(o4, a2, 1.0, o4, false);
  try {
    other.load(path);
    FAIL() << "expected cdm::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("obs_dim 3"), std::string::npos) << e.what();
  }
  EXPECT_EQ(other.size(), 1);
  ReplayBuffer other_act(kObs, kAct + 1, 8);
  EXPECT_THROW(other_act.load(path), Error);
  EXPECT_THROW(buf.load((dir.path() / "missing.pt").string()), InputError);
}

}  // namespace
}  // namespace cdm::data
