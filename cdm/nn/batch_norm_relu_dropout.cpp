#include "cdm/nn/batch_norm_relu_dropout.h"

#include <ATen/CPUGeneratorImpl.h>

#include <cmath>
#include <cstdint>
#include <mutex>

#include "cdm/core/error.h"
#include "cdm/nn/vector_path.h"

namespace cdm::nn {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// The dropout mask is a counter-based hash of each element's index under a key drawn from
// LibTorch's generator (seeded runs repeat their masks): stateless, so the mask is computed inside
// the vectorised forward loop instead of drawn serially into a buffer.
uint64_t draw_key() {
  auto gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  return gen.get<at::CPUGeneratorImpl>()->random64();
}

// murmur3's 32-bit finaliser: a bijection in which every input bit affects every output bit.
inline uint32_t fmix32(uint32_t x) {
  x ^= x >> 16;
  x *= 0x85ebca6bu;
  x ^= x >> 13;
  x *= 0xc2b2ae35u;
  x ^= x >> 16;
  return x;
}

// 32 uniform bits for element `index` under `key` (two rounds, each with one half of the key).
inline uint32_t dropout_bits(uint32_t index, uint64_t key) {
  return fmix32(fmix32(index * 0x9e3779b9u + static_cast<uint32_t>(key)) ^ static_cast<uint32_t>(key >> 32));
}

// Per member k: mean and inverse std over the B rows of the [B, W] block.
CDM_VECTOR_BODY void batch_stats_body(const float* __restrict h, int64_t B, int64_t W, float eps,
                                      float* __restrict mean, float* __restrict var, float* __restrict invstd) {
  for (int64_t w = 0; w < W; ++w) mean[w] = 0.0f, var[w] = 0.0f;
  for (int64_t b = 0; b < B; ++b) {
    const float* __restrict row = h + b * W;
    for (int64_t w = 0; w < W; ++w) mean[w] += row[w];
  }
  const float inv_b = 1.0f / static_cast<float>(B);
  for (int64_t w = 0; w < W; ++w) mean[w] *= inv_b;
  for (int64_t b = 0; b < B; ++b) {
    const float* __restrict row = h + b * W;
    for (int64_t w = 0; w < W; ++w) {
      const float d = row[w] - mean[w];
      var[w] += d * d;
    }
  }
  for (int64_t w = 0; w < W; ++w) {
    var[w] *= inv_b;
    invstd[w] = 1.0f / std::sqrt(var[w] + eps);
  }
}

// y = relu(gamma * (h - mean) * invstd + beta) * keep * scale; element e of the block (index
// first + e) is dropped when its 32 random bits fall below `drop_below` (= p · 2³²).
//
// Every loop body is branch-free: the hash is computed for every element (without dropout the
// loop has no hash at all) and each select picks between plain values, the arithmetic done on
// both sides. A select whose arm multiplies (`z > 0 ? z * keep : 0`) is control flow that only
// AVX-512's masked operations vectorise (GCC will not speculate a floating-point operation that
// may trap); written this way the AVX2 copy vectorises the same loops with 8 lanes. The values
// are the same: (z > 0 ? z : 0) · keep is z · keep or +0 for a finite keep.
CDM_VECTOR_BODY void forward_block_body(
    const float* __restrict h, const float* __restrict mean, const float* __restrict invstd,
    const float* __restrict gamma, const float* __restrict beta, uint64_t key, uint32_t first, uint64_t drop_below,
    float scale, int64_t B, int64_t W, float* __restrict y) {
  const uint32_t threshold = static_cast<uint32_t>(drop_below > 0xFFFFFFFFull ? 0xFFFFFFFFull : drop_below);
  const uint32_t width = static_cast<uint32_t>(W);
  for (int64_t b = 0; b < B; ++b) {
    const float* __restrict row = h + b * W;
    float* __restrict out = y + b * W;
    const uint32_t row_first = first + static_cast<uint32_t>(b) * width;
    if (drop_below == 0) {
      for (uint32_t w = 0; w < width; ++w) {
        const float z = gamma[w] * (row[w] - mean[w]) * invstd[w] + beta[w];
        out[w] = (z > 0.0f ? z : 0.0f) * scale;
      }
    } else {
      for (uint32_t w = 0; w < width; ++w) {
        const float z = gamma[w] * (row[w] - mean[w]) * invstd[w] + beta[w];
        const float keep = dropout_bits(row_first + w, key) >= threshold ? scale : 0.0f;
        out[w] = (z > 0.0f ? z : 0.0f) * keep;
      }
    }
  }
}

// Gradients of one member: g' = grad_y * scale where y > 0; dbeta = Σ g', dgamma = Σ g' x̂,
// dh = gamma * invstd / B * (B g' − dbeta − x̂ dgamma). Branch-free as forward_block:
// (y > 0 ? g : 0) · scale is g · scale or +0 for a finite scale.
CDM_VECTOR_BODY void backward_block_body(
    const float* __restrict gy, const float* __restrict y, const float* __restrict h, const float* __restrict mean,
    const float* __restrict invstd, const float* __restrict gamma, float scale, int64_t B, int64_t W,
    float* __restrict dh, float* __restrict dgamma, float* __restrict dbeta) {
  for (int64_t w = 0; w < W; ++w) dgamma[w] = 0.0f, dbeta[w] = 0.0f;
  for (int64_t b = 0; b < B; ++b) {
    const float *__restrict g = gy + b * W, *__restrict out = y + b * W, *__restrict row = h + b * W;
    for (int64_t w = 0; w < W; ++w) {
      const float gw = g[w];
      const float gz = (out[w] > 0.0f ? gw : 0.0f) * scale;
      dbeta[w] += gz;
      dgamma[w] += gz * (row[w] - mean[w]) * invstd[w];
    }
  }
  const float inv_b = 1.0f / static_cast<float>(B);
  for (int64_t b = 0; b < B; ++b) {
    const float *__restrict g = gy + b * W, *__restrict out = y + b * W, *__restrict row = h + b * W;
    float* __restrict d = dh + b * W;
    for (int64_t w = 0; w < W; ++w) {
      const float gw = g[w];
      const float gz = (out[w] > 0.0f ? gw : 0.0f) * scale;
      const float xhat = (row[w] - mean[w]) * invstd[w];
      d[w] = gamma[w] * invstd[w] * (gz - (dbeta[w] + xhat * dgamma[w]) * inv_b);
    }
  }
}

CDM_VECTOR_KERNEL(void, batch_stats,
                  (const float* __restrict h, int64_t B, int64_t W, float eps, float* __restrict mean,
                   float* __restrict var, float* __restrict invstd),
                  (h, B, W, eps, mean, var, invstd))
CDM_VECTOR_KERNEL(void, forward_block,
                  (const float* __restrict h, const float* __restrict mean, const float* __restrict invstd,
                   const float* __restrict gamma, const float* __restrict beta, uint64_t key, uint32_t first,
                   uint64_t drop_below, float scale, int64_t B, int64_t W, float* __restrict y),
                  (h, mean, invstd, gamma, beta, key, first, drop_below, scale, B, W, y))
CDM_VECTOR_KERNEL(void, backward_block,
                  (const float* __restrict gy, const float* __restrict y, const float* __restrict h,
                   const float* __restrict mean, const float* __restrict invstd, const float* __restrict gamma,
                   float scale, int64_t B, int64_t W, float* __restrict dh, float* __restrict dgamma,
                   float* __restrict dbeta),
                  (gy, y, h, mean, invstd, gamma, scale, B, W, dh, dgamma, dbeta))

class BatchNormReluDropoutFunction : public torch::autograd::Function<BatchNormReluDropoutFunction> {
 public:
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& h_in, const torch::Tensor& gamma_in,
                               const torch::Tensor& beta_in, double p, double eps) {
    const auto h = h_in.contiguous();
    const auto gamma = gamma_in.contiguous(), beta = beta_in.contiguous();
    const int64_t K = h.size(0), B = h.size(1), W = h.size(2);
    auto y = torch::empty_like(h);
    auto mean = torch::empty({K, 1, W}, h.options()), var = torch::empty_like(mean), invstd = torch::empty_like(mean);
    const uint64_t drop_below = static_cast<uint64_t>(std::llround(p * 4294967296.0));
    const float scale = p > 0.0 ? static_cast<float>(1.0 / (1.0 - p)) : 1.0f;
    const uint64_t key = drop_below > 0 ? draw_key() : 0;
    for (int64_t k = 0; k < K; ++k) {
      const float* hk = h.data_ptr<float>() + k * B * W;
      float* mk = mean.data_ptr<float>() + k * W;
      float* ik = invstd.data_ptr<float>() + k * W;
      batch_stats(hk, B, W, static_cast<float>(eps), mk, var.data_ptr<float>() + k * W, ik);
      forward_block(hk, mk, ik, gamma.data_ptr<float>() + k * W, beta.data_ptr<float>() + k * W, key,
                    static_cast<uint32_t>(k * B * W), drop_below, scale, B, W, y.data_ptr<float>() + k * B * W);
    }
    ctx->save_for_backward({h, gamma, y, mean, invstd});
    ctx->saved_data["scale"] = static_cast<double>(scale);
    ctx->mark_non_differentiable({mean, var});
    return {y, mean, var};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto &h = saved[0], &gamma = saved[1], &y = saved[2], &mean = saved[3], &invstd = saved[4];
    const auto gy = grads[0].defined() ? grads[0].contiguous() : torch::zeros_like(y);
    const float scale = static_cast<float>(ctx->saved_data["scale"].toDouble());
    const int64_t K = h.size(0), B = h.size(1), W = h.size(2);
    auto dh = torch::empty_like(h);
    auto dgamma = torch::empty_like(gamma), dbeta = torch::empty_like(gamma);
    for (int64_t k = 0; k < K; ++k) {
      backward_block(gy.data_ptr<float>() + k * B * W, y.data_ptr<float>() + k * B * W,
                     h.data_ptr<float>() + k * B * W, mean.data_ptr<float>() + k * W,
                     invstd.data_ptr<float>() + k * W, gamma.data_ptr<float>() + k * W, scale, B, W,
                     dh.data_ptr<float>() + k * B * W, dgamma.data_ptr<float>() + k * W,
                     dbeta.data_ptr<float>() + k * W);
    }
    return {dh, dgamma, dbeta, torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

bool batch_norm_relu_dropout_supported(const torch::Tensor& h) {
  return h.dim() == 3 && h.scalar_type() == torch::kFloat && h.device().is_cpu();
}

BatchNormReluDropout batch_norm_relu_dropout(const torch::Tensor& h, const torch::Tensor& gamma,
                                             const torch::Tensor& beta, double p, double eps) {
  if (!batch_norm_relu_dropout_supported(h)) {
    throw Error("batch_norm_relu_dropout: expects a float32 CPU tensor [K, B, W]");
  }
  const int64_t K = h.size(0), W = h.size(2);
  if (gamma.sizes() != torch::IntArrayRef{K, 1, W} || beta.sizes() != torch::IntArrayRef{K, 1, W} ||
      gamma.scalar_type() != torch::kFloat || beta.scalar_type() != torch::kFloat) {
    throw Error("batch_norm_relu_dropout: gamma and beta must be float32 [K, 1, W]");
  }
  if (!(p >= 0.0 && p < 1.0)) throw Error("batch_norm_relu_dropout: p must lie in [0, 1)");
  if (h.size(1) < 1) throw Error("batch_norm_relu_dropout: empty batch");
  const auto out = BatchNormReluDropoutFunction::apply(h, gamma, beta, p, eps);
  return {out[0], out[1], out[2]};
}

}  // namespace cdm::nn
