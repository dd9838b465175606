// Env::snapshot/restore: an environment restored mid-episode steps exactly as the original does.

#include <cmath>
#include <cstddef>
#include <cstring>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "envs/mujoco_env.h"
#include "envs/registry.h"

namespace cdm::envs {
namespace {

using ::testing::HasSubstr;

struct Trace {
  std::vector<std::vector<double>> obs;
  std::vector<double> rewards;
  std::vector<int> ends;  // 0 running, 1 terminated, 2 truncated
};

// `steps` steps of actions drawn from `actions`, resetting at each episode end.
Trace run(Env& env, Rng& actions, int steps) {
  const auto& spec = env.spec();
  Trace t;
  std::vector<double> a(static_cast<size_t>(spec.act_dim)), obs(static_cast<size_t>(spec.obs_dim));
  for (int i = 0; i < steps; ++i) {
    for (int j = 0; j < spec.act_dim; ++j) a[j] = actions.uniform(spec.act_low[j], spec.act_high[j]);
    const auto info = env.step_into(a.data(), obs.data());
    t.obs.push_back(obs);
    t.rewards.push_back(info.reward);
    t.ends.push_back(info.terminated ? 1 : info.truncated ? 2 : 0);
    if (info.terminated || info.truncated) {
      env.reset_into(obs.data());
      t.obs.push_back(obs);
    }
  }
  return t;
}

class EnvSnapshot : public ::testing::TestWithParam<std::string> {};

TEST_P(EnvSnapshot, ARestoredEnvironmentStepsAsTheOriginal) {
  EnvOptions options;
  options.name = GetParam();
  options.max_episode_steps = 60;  // several resets inside the traces
  auto original = make_env(options);
  original->seed(7);
  original->reset();
  Rng actions(3);
  run(*original, actions, 37);  // mid-episode, with the solver warmed up
  const auto bytes = snapshot_bytes(*original);
  const int elapsed = original->elapsed_steps();
  const auto action_state = actions.state();
  const auto expected = run(*original, actions, 150);

  auto copy = make_env(options);  // a fresh instance, seeded otherwise, at its own start state
  copy->seed(99);
  copy->reset();
  restore_bytes(*copy, bytes, "snapshot");
  EXPECT_EQ(copy->elapsed_steps(), elapsed);
  actions.set_state(action_state);
  const auto got = run(*copy, actions, 150);
  ASSERT_EQ(got.obs.size(), expected.obs.size());
  for (size_t i = 0; i < got.obs.size(); ++i) ASSERT_EQ(got.obs[i], expected.obs[i]) << "observation " << i;
  EXPECT_EQ(got.rewards, expected.rewards);
  EXPECT_EQ(got.ends, expected.ends);
}

INSTANTIATE_TEST_SUITE_P(Registered, EnvSnapshot,
                         ::testing::Values("pendulum", "cartpole_continuous", "reacher", "half_cheetah", "walker2d"));

TEST(EnvSnapshotRecord, AnotherEnvironmentsOrADamagedRecordIsRefused) {
  auto pendulum = make_env("pendulum");
  auto cartpole = make_env("cartpole_continuous");
  pendulum->reset(1);
  auto bytes = snapshot_bytes(*pendulum);
  try {
    restore_bytes(*cartpole, bytes, "the checkpoint's snapshot");
    FAIL() << "a pendulum snapshot was restored into cartpole";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("'pendulum' environment, not 'cartpole_continuous'"));
  }
  auto shorter = bytes;
  shorter.pop_back();
  EXPECT_THROW(restore_bytes(*pendulum, shorter, "snapshot"), Error);
  auto longer = bytes;
  longer.push_back(0);
  try {
    restore_bytes(*pendulum, longer, "snapshot");
    FAIL() << "a record with a byte too many was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("left over"));
  }
  EXPECT_THROW(restore_bytes(*pendulum, {}, "snapshot"), Error);
  // A MuJoCo record of another model.
  auto reacher = make_env("reacher"), cheetah = make_env("half_cheetah");
  reacher->reset(1);
  auto r = snapshot_bytes(*reacher);
  // Rename it so that the name check passes and the data sizes are what is compared.
  const std::string from = "reacher", to = "half_cheetah";
  const uint32_t length = static_cast<uint32_t>(to.size());
  std::vector<uint8_t> renamed(sizeof length);
  std::memcpy(renamed.data(), &length, sizeof length);
  renamed.insert(renamed.end(), to.begin(), to.end());
  renamed.insert(renamed.end(), r.begin() + static_cast<long>(sizeof(uint32_t) + from.size()), r.end());
  try {
    restore_bytes(*cheetah, renamed, "snapshot");
    FAIL() << "a reacher record was restored into half_cheetah";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("MuJoCo data"));
  }
}

TEST(EnvSnapshotRecord, AMujocoRecordWithImpossibleCountsOrStateIsRefused) {
  auto env = make_env("walker2d");
  env->reset(2);
  const auto good = snapshot_bytes(*env);
  // name length, name, header size and buffer size (8 bytes each), then mjData's info header.
  const size_t header_at = sizeof(uint32_t) + std::string("walker2d").size() + 16;
  auto poke = [&](size_t offset, int value) {
    auto b = good;
    std::memcpy(b.data() + header_at + offset, &value, sizeof value);
    return b;
  };
  for (const auto& [offset, value] : {std::pair<size_t, int>{offsetof(mjData, pstack), -8},
                                      {offsetof(mjData, ncon), 1 << 30}, {offsetof(mjData, nefc), -1}}) {
    try {
      restore_bytes(*env, poke(offset, value), "snapshot");
      FAIL() << "a record with a count of " << value << " at offset " << offset << " was restored";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("impossible counts"));
    }
  }
  // A NaN position in the buffer (qpos comes first in it).
  auto nan_qpos = good;
  const double nan = std::nan("");
  const size_t buffer_at = header_at + offsetof(mjData, buffer);
  const auto* mj = find_mujoco_env(*env);
  ASSERT_NE(mj, nullptr);
  const auto qpos_at = buffer_at + static_cast<size_t>(reinterpret_cast<const uint8_t*>(mj->data()->qpos) -
                                                       static_cast<const uint8_t*>(mj->data()->buffer));
  std::memcpy(nan_qpos.data() + qpos_at, &nan, sizeof nan);
  EXPECT_THAT([&] { restore_bytes(*env, nan_qpos, "snapshot"); }, ::testing::ThrowsMessage<Error>(HasSubstr("not finite")));
  // The good record still restores afterwards.
  restore_bytes(*env, good, "snapshot");
  EXPECT_NO_THROW(env->step(std::vector<double>(6, 0.1)));
}

}  // namespace
}  // namespace cdm::envs
