#include "envs/wrappers.h"

#include <cmath>

#include <fmt/format.h>
#include <torch/torch.h>

#include "cdm/core/error.h"

namespace cdm::envs {

TimeLimit::TimeLimit(std::unique_ptr<Env> inner, int max_steps)
    : EnvWrapper(std::move(inner)), spec_(inner_->spec()), max_steps_(max_steps) {
  if (max_steps < 1) throw ConfigError(fmt::format("time limit {}: must be >= 1", max_steps));
  spec_.max_episode_steps = max_steps;
}

void TimeLimit::reset_into(double* obs) {
  steps_ = 0;
  inner_->reset_into(obs);
}

StepInfo TimeLimit::step_into(const double* action, double* obs) {
  StepInfo info = inner_->step_into(action, obs);
  ++steps_;
  if (steps_ >= max_steps_) info.truncated = true;
  return info;
}

RescaleAction::RescaleAction(std::unique_ptr<Env> inner) : EnvWrapper(std::move(inner)), spec_(inner_->spec()) {
  const size_t m = static_cast<size_t>(spec_.act_dim);
  scale_.resize(m);
  offset_.resize(m);
  buf_.resize(m);
  for (size_t i = 0; i < m; ++i) {
    scale_[i] = 0.5 * (spec_.act_high[i] - spec_.act_low[i]);
    offset_[i] = 0.5 * (spec_.act_high[i] + spec_.act_low[i]);
  }
  spec_.act_low.assign(m, -1.0);
  spec_.act_high.assign(m, 1.0);
}

StepInfo RescaleAction::step_into(const double* action, double* obs) {
  for (size_t i = 0; i < buf_.size(); ++i) buf_[i] = offset_[i] + scale_[i] * action[i];
  return inner_->step_into(buf_.data(), obs);
}

torch::Tensor RescaleAction::to_native(const torch::Tensor& act) const {
  auto opts = act.options();
  auto scale = torch::tensor(scale_, torch::kDouble).to(opts);
  auto offset = torch::tensor(offset_, torch::kDouble).to(opts);
  return act * scale + offset;
}

torch::Tensor RescaleAction::reward(const torch::Tensor& obs, const torch::Tensor& act,
                                    const torch::Tensor& next_obs) const {
  return inner_->reward(obs, to_native(act), next_obs);
}

CostSignal::CostSignal(std::unique_ptr<Env> inner, double threshold)
    : EnvWrapper(std::move(inner)), threshold_(threshold) {
  if (!(threshold >= 0.0)) throw ConfigError(fmt::format("cost threshold {}: must be >= 0", threshold));
}

StepInfo CostSignal::step_into(const double* action, double* obs) {
  StepInfo info = inner_->step_into(action, obs);
  info.cost = inner_->constraint_value() > threshold_ ? 1.0 : 0.0;
  return info;
}

ObservationNoise::ObservationNoise(std::unique_ptr<Env> inner, std::vector<double> std)
    : EnvWrapper(std::move(inner)), std_(std::move(std)), rng_(0) {
  if (std_.size() != static_cast<size_t>(spec().obs_dim)) {
    throw ConfigError(fmt::format("observation noise: {} standard deviations for {} observation dimensions",
                                  std_.size(), spec().obs_dim));
  }
  for (double s : std_) {
    if (!(s >= 0.0) || !std::isfinite(s)) {
      throw ConfigError(fmt::format("observation noise: standard deviation {} must be finite and >= 0", s));
    }
  }
}

void ObservationNoise::seed(uint64_t s) {
  inner_->seed(s);
  rng_ = Rng(derive_seed(s, 0x0b5e));
}

void ObservationNoise::perturb(double* obs) const {
  for (size_t i = 0; i < std_.size(); ++i) obs[i] += std_[i] * rng_.normal();
}

void ObservationNoise::reset_into(double* obs) {
  inner_->reset_into(obs);
  perturb(obs);
}

StepInfo ObservationNoise::step_into(const double* action, double* obs) {
  const StepInfo info = inner_->step_into(action, obs);
  perturb(obs);
  return info;
}

void ObservationNoise::observe(double* obs) const {
  inner_->observe(obs);
  perturb(obs);
}

void TimeLimit::snapshot(ByteWriter& out) const {
  inner_->snapshot(out);
  out.put(steps_);
}

void TimeLimit::restore(ByteReader& in) {
  inner_->restore(in);
  steps_ = in.get<int>();
}

}  // namespace cdm::envs
