#include "cdm/agents/evaluation.h"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "envs/registry.h"

namespace cdm::agents {
namespace {

thread_local EvaluationObserver* t_observer = nullptr;

}  // namespace

ScopedEvaluationObserver::ScopedEvaluationObserver(EvaluationObserver* observer) : previous_(t_observer) {
  t_observer = observer;
}

ScopedEvaluationObserver::~ScopedEvaluationObserver() { t_observer = previous_; }

EvalResult evaluate_policy(const envs::EnvOptions& options, const Policy& policy, int episodes, uint64_t seed,
                           const std::function<void()>& episode_start) {
  if (episodes < 1) throw Error(fmt::format("evaluation needs at least one episode, got {}", episodes));
  auto env = envs::make_env(options);
  env->seed(seed);
  const auto& spec = env->spec();
  std::vector<double> obs(static_cast<size_t>(spec.obs_dim)), act(static_cast<size_t>(spec.act_dim));
  EvalResult r;
  EvaluationObserver* const observer = t_observer;
  for (int e = 0; e < episodes; ++e) {
    env->reset_into(obs.data());
    if (episode_start) episode_start();
    if (observer) observer->episode_start(e, *env);
    double total = 0.0, cost = 0.0;
    for (int t = 1;; ++t) {
      policy(obs.data(), act.data());
      const auto info = env->step_into(act.data(), obs.data());
      total += info.reward;
      cost += info.cost;
      if (observer) observer->step(e, t, *env, info, total);
      if (info.terminated || info.truncated) {
        if (observer) observer->episode_end(e, t, total);
        break;
      }
    }
    r.returns.push_back(total);
    r.costs.push_back(cost);
  }
  double sum = 0.0, sq = 0.0, cost_sum = 0.0;
  for (double x : r.returns) sum += x;
  for (double c : r.costs) cost_sum += c;
  r.mean = sum / episodes;
  r.cost = cost_sum / episodes;
  for (double x : r.returns) sq += (x - r.mean) * (x - r.mean);
  r.std = std::sqrt(sq / episodes);
  return r;
}

}  // namespace cdm::agents
