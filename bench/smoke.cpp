#include "bench/smoke.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <string>

#include <fmt/format.h>

#include "cdm/core/config.h"

namespace cdm::bench {

bool smoke() {
  static const bool on = [] {
    const char* v = std::getenv("CDM_BENCH_SMOKE");
    return v != nullptr && std::string(v) != "" && std::string(v) != "0";
  }();
  return on;
}

void shrink_for_smoke(agents::RunConfig& config) {
  if (!smoke()) return;
  // Small enough for seconds, large enough for every code path: the warm-up fills one batch of 256,
  // an iteration still trains every network and rolls the model out.
  static const std::map<std::string, double> smallest{
      {"schedule.warmup_steps", 300},    {"schedule.iteration_steps", 50}, {"schedule.model_updates", 2},
      {"schedule.metric_updates", 2},    {"schedule.policy_updates", 2},   {"schedule.updates_per_step", 1},
      {"schedule.rollout_batch", 256},   {"schedule.train_every", 50},     {"schedule.epoch_steps", 100},
      {"model_train.max_epochs", 2},     {"model_train.patience", 1},      {"planner.population", 20},
      {"planner.particles", 2},          {"planner.iterations", 2},        {"planner.horizon", 5},
  };
  for (const auto& [key, value] : config::values(config)) {
    const auto it = smallest.find(key);
    if (it == smallest.end()) continue;
    const double now = std::stod(value);
    // A 0 means "off" or "automatic" and stays, except a model fit's epochs ("until early stopping").
    const bool unbounded_fit = key == "model_train.max_epochs" && now == 0;
    if (now > it->second || unbounded_fit) config::apply_override(config, fmt::format("{}={}", key, it->second));
  }
}

double min_time(double seconds) { return smoke() ? 1e-3 : seconds; }

int64_t timed_steps(int64_t steps) { return smoke() ? std::max<int64_t>(1, steps / 10) : steps; }

}  // namespace cdm::bench
