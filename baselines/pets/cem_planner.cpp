#include "baselines/pets/cem_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::baselines {

void CemConfig::visit(config::Visitor& v) {
  v.field("horizon", horizon, "planning horizon (steps of each action sequence)", config::closed(1, 1000));
  v.field("population", population, "action sequences per CEM round", config::closed(1, 1000000));
  v.field("elite_ratio", elite_ratio, "fraction of the population kept as elites", config::open_closed(0, 1));
  v.field("iterations", iterations, "CEM rounds per planned action", config::closed(1, 1000));
  v.field("alpha", alpha, "smoothing: the new mean/variance keep this share of the old", config::closed_open(0, 1));
  v.field("particles", particles, "model particles per action sequence (their returns are averaged)",
          config::closed(1, 10000));
}

int CemConfig::elites() const {
  return std::max(1, static_cast<int>(std::floor(elite_ratio * population)));
}

CemPlanner::CemPlanner(const CemConfig& config, const std::vector<double>& act_low,
                       const std::vector<double>& act_high, torch::Device device)
    : config_(config) {
  if (act_low.empty() || act_low.size() != act_high.size()) throw Error("CemPlanner: malformed action box");
  const auto opts = torch::TensorOptions().dtype(torch::kFloat).device(device);
  low_ = torch::tensor(act_low, torch::kDouble).to(opts);
  high_ = torch::tensor(act_high, torch::kDouble).to(opts);
  centre_ = ((low_ + high_) / 2).expand({config.horizon, -1}).contiguous();
  initial_var_ = ((high_ - low_).square() / 16).expand({config.horizon, -1}).contiguous();
  reset();
}

void CemPlanner::reset() { warm_start_ = centre_.clone(); }

void CemPlanner::set_warm_start(const torch::Tensor& mean) {
  if (!mean.defined() || mean.sizes() != centre_.sizes() || !torch::isfinite(mean).all().item<bool>()) {
    throw Error(fmt::format("CemPlanner: the warm start must be {} finite values of shape [{}, {}]", centre_.numel(),
                            centre_.size(0), centre_.size(1)));
  }
  warm_start_ = mean.to(centre_.options()).clone();
}

torch::Tensor CemPlanner::truncated_normal(at::IntArrayRef shape, const torch::TensorOptions& options) {
  auto x = torch::randn(shape, options);
  for (;;) {
    const auto outside = x.abs().gt(2.0);
    if (!outside.any().item<bool>()) return x;
    x = torch::where(outside, torch::randn(shape, options), x);
  }
}

torch::Tensor CemPlanner::plan(const SequenceObjective& objective) {
  torch::NoGradGuard no_grad;
  const int64_t P = config_.population, H = config_.horizon, m = low_.size(0);
  const int E = config_.elites();
  auto mean = warm_start_;
  auto var = initial_var_;
  last_best_ = -std::numeric_limits<double>::infinity();
  for (int it = 0; it < config_.iterations; ++it) {
    // ±2σ stays inside the box.
    const auto room = torch::minimum((mean - low_) / 2, (high_ - mean) / 2).square();
    const auto sd = torch::sqrt(torch::minimum(room, var));
    auto samples = truncated_normal({P, H, m}, mean.options()) * sd + mean;
    samples = torch::clamp(samples, low_, high_);
    auto values = objective(samples);
    if (values.dim() != 1 || values.size(0) != P) {
      throw Error(fmt::format("CemPlanner: the objective returned {} values for {} sequences", values.numel(), P));
    }
    values = torch::nan_to_num(values.to(torch::kFloat), -std::numeric_limits<float>::max());
    const auto [best, idx] = torch::topk(values, E);
    const auto elite = samples.index_select(0, idx);
    mean = config_.alpha * mean + (1 - config_.alpha) * elite.mean(0);
    var = config_.alpha * var + (1 - config_.alpha) * elite.var(0, /*unbiased=*/false);
    last_best_ = std::max(last_best_, best[0].item<double>());
  }
  last_solution_ = mean;
  warm_start_ = torch::cat({mean.narrow(0, 1, H - 1), centre_.narrow(0, 0, 1)});
  return mean[0].clone();
}

}  // namespace cdm::baselines
