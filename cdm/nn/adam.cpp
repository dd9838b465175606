#include "cdm/nn/adam.h"

#include <cmath>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/nn/vector_path.h"

namespace cdm::nn {
namespace {

// One Adam step on n floats: m ← β₁m + (1−β₁)g, v ← β₂v + (1−β₂)g², p ← p − s·m / (√v·c + ε)
// with s = lr / (1 − β₁ᵗ) and c = 1 / √(1 − β₂ᵗ).
struct Coefficients {
  float beta1, beta2, step_size, inv_sqrt_bc2, eps;
};

void adam_scalar(float* __restrict p, const float* __restrict g, float* __restrict m, float* __restrict v, int64_t n,
                 const Coefficients& k) {
  for (int64_t i = 0; i < n; ++i) {
    const float gi = g[i];
    const float mi = k.beta1 * m[i] + (1.0f - k.beta1) * gi;
    const float vi = k.beta2 * v[i] + (1.0f - k.beta2) * gi * gi;
    m[i] = mi;
    v[i] = vi;
    p[i] -= k.step_size * mi / (std::sqrt(vi) * k.inv_sqrt_bc2 + k.eps);
  }
}

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define CDM_ADAM_AVX2 1
__attribute__((target("avx2,fma"))) void adam_avx2(float* __restrict p, const float* __restrict g,
                                                   float* __restrict m, float* __restrict v, int64_t n,
                                                   const Coefficients& k) {
  const __m256 b1 = _mm256_set1_ps(k.beta1), c1 = _mm256_set1_ps(1.0f - k.beta1);
  const __m256 b2 = _mm256_set1_ps(k.beta2), c2 = _mm256_set1_ps(1.0f - k.beta2);
  const __m256 ss = _mm256_set1_ps(k.step_size), isb = _mm256_set1_ps(k.inv_sqrt_bc2), eps = _mm256_set1_ps(k.eps);
  int64_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 gi = _mm256_loadu_ps(g + i);
    const __m256 mi = _mm256_fmadd_ps(b1, _mm256_loadu_ps(m + i), _mm256_mul_ps(c1, gi));
    const __m256 vi = _mm256_fmadd_ps(b2, _mm256_loadu_ps(v + i), _mm256_mul_ps(c2, _mm256_mul_ps(gi, gi)));
    _mm256_storeu_ps(m + i, mi);
    _mm256_storeu_ps(v + i, vi);
    const __m256 den = _mm256_fmadd_ps(_mm256_sqrt_ps(vi), isb, eps);
    _mm256_storeu_ps(p + i, _mm256_sub_ps(_mm256_loadu_ps(p + i), _mm256_div_ps(_mm256_mul_ps(ss, mi), den)));
  }
  adam_scalar(p + i, g + i, m + i, v + i, n - i, k);
}
#endif

}  // namespace

Adam::Adam(std::vector<torch::Tensor> params, const AdamOptions& options)
    : params_(std::move(params)), options_(options) {
  torch::NoGradGuard no_grad;
  for (const auto& p : params_) {
    exp_avg_.push_back(torch::zeros_like(p, torch::MemoryFormat::Contiguous));
    exp_avg_sq_.push_back(torch::zeros_like(p, torch::MemoryFormat::Contiguous));
  }
}

void Adam::step() {
  torch::NoGradGuard no_grad;
  ++steps_;
  const auto& o = options_;
  const double bc1 = 1.0 - std::pow(o.beta1, static_cast<double>(steps_));
  const double bc2 = 1.0 - std::pow(o.beta2, static_cast<double>(steps_));
  const Coefficients k{static_cast<float>(o.beta1), static_cast<float>(o.beta2), static_cast<float>(o.lr / bc1),
                       static_cast<float>(1.0 / std::sqrt(bc2)), static_cast<float>(o.eps)};
  for (size_t i = 0; i < params_.size(); ++i) {
    auto& p = params_[i];
    if (!p.grad().defined()) continue;
    // L2 weight decay joins the gradient: g + w·p.
    const auto g = o.weight_decay != 0.0 ? p.grad().add(p, o.weight_decay) : p.grad();
    auto& m = exp_avg_[i];
    auto& v = exp_avg_sq_[i];
    if (p.device().is_cpu() && p.scalar_type() == torch::kFloat && g.scalar_type() == torch::kFloat &&
        p.is_contiguous() && g.is_contiguous()) {
      float* pp = p.data_ptr<float>();
      const float* gp = g.data_ptr<float>();
      float* mp = m.data_ptr<float>();
      float* vp = v.data_ptr<float>();
#ifdef CDM_ADAM_AVX2
      // The AVX2 kernel serves the AVX-512 path too (the update is bound by memory, not lanes).
      if (vector_path() != VectorPath::baseline) {
        adam_avx2(pp, gp, mp, vp, p.numel(), k);
        continue;
      }
#endif
      adam_scalar(pp, gp, mp, vp, p.numel(), k);
    } else {
      m.lerp_(g, 1.0 - o.beta1);
      v.mul_(o.beta2).addcmul_(g, g, 1.0 - o.beta2);
      p.addcdiv_(m, v.sqrt().mul_(1.0 / std::sqrt(bc2)).add_(o.eps), -o.lr / bc1);
    }
  }
}

void Adam::zero_grad() {
  for (auto& p : params_) p.mutable_grad() = torch::Tensor();
}

void Adam::save(torch::serialize::OutputArchive& archive) const {
  archive.write("steps", c10::IValue(steps_));
  archive.write("count", c10::IValue(static_cast<int64_t>(params_.size())));
  for (size_t i = 0; i < params_.size(); ++i) {
    archive.write("exp_avg" + std::to_string(i), exp_avg_[i]);
    archive.write("exp_avg_sq" + std::to_string(i), exp_avg_sq_[i]);
  }
}

Adam::State Adam::read(torch::serialize::InputArchive& archive, const std::string& what) const {
  c10::IValue steps, count;
  if (!archive.try_read("steps", steps) || !archive.try_read("count", count) || !steps.isInt() || !count.isInt() ||
      steps.toInt() < 0) {
    throw Error(fmt::format("malformed optimiser state '{}'", what));
  }
  if (count.toInt() != static_cast<int64_t>(params_.size())) {
    throw Error(fmt::format("optimiser state '{}' covers {} parameters, this optimiser has {}", what, count.toInt(),
                            params_.size()));
  }
  State out;
  out.steps = steps.toInt();
  for (size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor m, v;
    if (!archive.try_read("exp_avg" + std::to_string(i), m) || !archive.try_read("exp_avg_sq" + std::to_string(i), v) ||
        m.sizes() != params_[i].sizes() || v.sizes() != params_[i].sizes()) {
      throw Error(fmt::format("optimiser state '{}' has missing or misshapen moments", what));
    }
    out.exp_avg.push_back(m.to(params_[i].device(), params_[i].scalar_type()).contiguous());
    out.exp_avg_sq.push_back(v.to(params_[i].device(), params_[i].scalar_type()).contiguous());
  }
  return out;
}

void Adam::commit(State state) {
  steps_ = state.steps;
  exp_avg_ = std::move(state.exp_avg);
  exp_avg_sq_ = std::move(state.exp_avg_sq);
}

void Adam::load(torch::serialize::InputArchive& archive, const std::string& what) { commit(read(archive, what)); }

}  // namespace cdm::nn
