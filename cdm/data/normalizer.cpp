#include "cdm/data/normalizer.h"

#include <cmath>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::data {

RunningNormalizer::RunningNormalizer(int64_t dim, double min_std, torch::Device device)
    : dim_(dim), min_std_(min_std), device_(device) {
  if (dim <= 0) throw Error(fmt::format("RunningNormalizer: dim = {} must be positive", dim));
  if (!(min_std > 0.0) || !std::isfinite(min_std)) {
    throw Error(fmt::format("RunningNormalizer: min_std = {} must be positive and finite", min_std));
  }
  reset();
}

void RunningNormalizer::reset() {
  count_ = 0.0;
  mean_ = torch::zeros({dim_}, torch::kDouble);
  m2_ = torch::zeros({dim_}, torch::kDouble);
  refresh();
}

void RunningNormalizer::check_rows(const torch::Tensor& x, const char* what) const {
  if (!x.defined() || x.dim() != 2 || x.size(1) != dim_) {
    throw Error(fmt::format("RunningNormalizer::{}: expected a [N, {}] tensor, got {}", what, dim_,
                            x.defined() ? c10::str(x.sizes()) : std::string("an undefined tensor")));
  }
  if (!x.is_floating_point()) throw Error(fmt::format("RunningNormalizer::{}: expected a floating tensor", what));
}

void RunningNormalizer::update(const torch::Tensor& x) {
  check_rows(x, "update");
  const int64_t n = x.size(0);
  if (n == 0) return;
  torch::NoGradGuard no_grad;
  const auto xd = x.detach().to(torch::kCPU, torch::kDouble);
  if (!torch::isfinite(xd).all().item<bool>()) throw Error("RunningNormalizer::update: non-finite value in the data");
  const auto mean_b = xd.mean(0);
  const auto m2_b = (xd - mean_b).square_().sum(0);
  const double nb = static_cast<double>(n);
  if (count_ == 0.0) {
    mean_ = mean_b;
    m2_ = m2_b;
  } else {
    // Chan et al.: δ = μ_b − μ_a, μ = μ_a + δ·n_b/n, M2 = M2_a + M2_b + δ²·n_a·n_b/n.
    const double na = count_, total = na + nb;
    const auto delta = mean_b - mean_;
    mean_ = mean_ + delta * (nb / total);
    m2_ = m2_ + m2_b + delta.square() * (na * nb / total);
  }
  count_ += nb;
  refresh();
}

void RunningNormalizer::fit(const torch::Tensor& x) {
  check_rows(x, "fit");
  if (x.size(0) == 0) throw Error("RunningNormalizer::fit: needs at least one row");
  RunningNormalizer fresh(dim_, min_std_, device_);
  fresh.update(x);
  *this = std::move(fresh);
}

torch::Tensor RunningNormalizer::var_f64() const {
  return count_ > 0.0 ? m2_ / count_ : torch::ones({dim_}, torch::kDouble);
}

void RunningNormalizer::refresh() {
  const auto sd = var_f64().sqrt().clamp_min(min_std_);
  mean_f_ = mean_.to(device_, torch::kFloat);
  std_f_ = sd.to(device_, torch::kFloat);
}

void RunningNormalizer::to(torch::Device device) {
  device_ = device;
  refresh();
}

namespace {
void check_last_dim(const torch::Tensor& x, int64_t dim, const char* what) {
  if (!x.defined() || x.dim() == 0 || x.size(-1) != dim) {
    throw Error(fmt::format("RunningNormalizer::{}: expected a [..., {}] tensor, got {}", what, dim,
                            x.defined() ? c10::str(x.sizes()) : std::string("an undefined tensor")));
  }
}
}  // namespace

torch::Tensor RunningNormalizer::normalize(const torch::Tensor& x) const {
  check_last_dim(x, dim_, "normalize");
  return (x - mean_f_) / std_f_;
}

torch::Tensor RunningNormalizer::denormalize(const torch::Tensor& x) const {
  check_last_dim(x, dim_, "denormalize");
  return torch::addcmul(mean_f_, x, std_f_);
}

torch::Tensor RunningNormalizer::denormalize_scale(const torch::Tensor& x) const {
  check_last_dim(x, dim_, "denormalize_scale");
  return x * std_f_;
}

void RunningNormalizer::save(torch::serialize::OutputArchive& archive) const {
  archive.write("dim", c10::IValue(dim_));
  archive.write("min_std", c10::IValue(min_std_));
  archive.write("count", c10::IValue(count_));
  archive.write("mean", mean_);
  archive.write("m2", m2_);
}

void RunningNormalizer::load(torch::serialize::InputArchive& archive) {
  c10::IValue dim, min_std, count;
  torch::Tensor mean, m2;
  if (!archive.try_read("dim", dim) || !archive.try_read("min_std", min_std) || !archive.try_read("count", count) ||
      !archive.try_read("mean", mean) || !archive.try_read("m2", m2) || !dim.isInt() || !min_std.isDouble() ||
      !count.isDouble()) {
    throw Error("RunningNormalizer::load: the archive holds no normaliser (missing or mistyped entries)");
  }
  if (dim.toInt() != dim_) {
    throw Error(fmt::format("RunningNormalizer::load: the archive has dim {}, this normaliser has dim {}",
                            dim.toInt(), dim_));
  }
  if (mean.sizes() != torch::IntArrayRef{dim_} || m2.sizes() != torch::IntArrayRef{dim_} ||
      !(count.toDouble() >= 0.0) || !(min_std.toDouble() > 0.0)) {
    throw Error("RunningNormalizer::load: malformed statistics in the archive");
  }
  min_std_ = min_std.toDouble();
  count_ = count.toDouble();
  mean_ = mean.to(torch::kCPU, torch::kDouble).clone();
  m2_ = m2.to(torch::kCPU, torch::kDouble).clone();
  refresh();
}

torch::Tensor input_scale(const torch::Tensor& std) {
  return torch::where(std < kConstantSpread, torch::ones_like(std), std);
}

}  // namespace cdm::data
