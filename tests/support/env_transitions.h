#pragma once
// Random-action transitions of an environment, stacked as tensors, for comparing
// the batched reward and termination functions with step().

#include <vector>

#include <torch/torch.h>

#include "cdm/core/random.h"
#include "envs/env.h"

namespace cdm::test {

struct Transitions {
  torch::Tensor obs;         // [N, obs_dim] float64
  torch::Tensor act;         // [N, act_dim] float64
  torch::Tensor next_obs;    // [N, obs_dim] float64
  torch::Tensor reward;      // [N] float64, from step()
  torch::Tensor terminated;  // [N] bool, from step()
  int episodes = 0;          // episodes started
};

// Steps `env` for n transitions with actions uniform in `action_scale` × the action
// bounds, resetting after a terminating step and every `episode_steps` steps.
inline Transitions collect_transitions(envs::Env& env, int n, uint64_t seed, int episode_steps,
                                       double action_scale = 1.0) {
  const auto& spec = env.spec();
  const int od = spec.obs_dim, ad = spec.act_dim;
  std::vector<double> obs(static_cast<size_t>(n) * od), next(static_cast<size_t>(n) * od),
      act(static_cast<size_t>(n) * ad), rew(static_cast<size_t>(n));
  std::vector<char> term(static_cast<size_t>(n));
  Rng rng(seed ^ 0x9e3779b97f4a7c15ULL);
  Transitions t;
  env.seed(seed);
  std::vector<double> cur(static_cast<size_t>(od));
  env.reset_into(cur.data());
  t.episodes = 1;
  int in_episode = 0;
  for (int i = 0; i < n; ++i) {
    double* a = &act[static_cast<size_t>(i) * ad];
    for (int j = 0; j < ad; ++j) a[j] = action_scale * rng.uniform(spec.act_low[j], spec.act_high[j]);
    std::copy(cur.begin(), cur.end(), obs.begin() + static_cast<long>(i) * od);
    const auto info = env.step_into(a, &next[static_cast<size_t>(i) * od]);
    rew[static_cast<size_t>(i)] = info.reward;
    term[static_cast<size_t>(i)] = info.terminated;
    std::copy(next.begin() + static_cast<long>(i) * od, next.begin() + static_cast<long>(i + 1) * od, cur.begin());
    if (info.terminated || ++in_episode >= episode_steps) {
      env.reset_into(cur.data());
      ++t.episodes;
      in_episode = 0;
    }
  }
  const auto f64 = torch::TensorOptions().dtype(torch::kDouble);
  t.obs = torch::from_blob(obs.data(), {n, od}, f64).clone();
  t.next_obs = torch::from_blob(next.data(), {n, od}, f64).clone();
  t.act = torch::from_blob(act.data(), {n, ad}, f64).clone();
  t.reward = torch::from_blob(rew.data(), {n}, f64).clone();
  t.terminated = torch::from_blob(term.data(), {n}, torch::TensorOptions().dtype(torch::kBool)).clone();
  return t;
}

}  // namespace cdm::test
