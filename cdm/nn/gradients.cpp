#include "cdm/nn/gradients.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/nn/vector_path.h"

namespace cdm::nn {
namespace {

// Σ g² in 16 float lanes per block of 4,096, the blocks summed in double.
CDM_VECTOR_BODY double sum_squares_body(const float* __restrict g, int64_t n) {
  constexpr int64_t kLanes = 16, kBlock = 4096;
  double total = 0.0;
  for (int64_t start = 0; start < n; start += kBlock) {
    const int64_t end = std::min(n, start + kBlock);
    float acc[kLanes] = {};
    int64_t i = start;
    for (; i + kLanes <= end; i += kLanes)
      for (int64_t l = 0; l < kLanes; ++l) acc[l] += g[i + l] * g[i + l];
    for (; i < end; ++i) acc[0] += g[i] * g[i];
    for (int64_t l = 0; l < kLanes; ++l) total += static_cast<double>(acc[l]);
  }
  return total;
}

CDM_VECTOR_KERNEL(double, sum_squares, (const float* __restrict g, int64_t n), (g, n))

CDM_VECTOR_BODY void scale_body(float* __restrict g, int64_t n, float c) {
  for (int64_t i = 0; i < n; ++i) g[i] *= c;
}
CDM_VECTOR_KERNEL(void, scale, (float* __restrict g, int64_t n, float c), (g, n, c))

// Dense float32 CPU gradients are clipped in two passes over their memory, without tensor ops.
bool raw_path(const std::vector<torch::Tensor>& params) {
  for (const auto& p : params) {
    const auto& g = p.grad();
    if (g.defined() && (!g.device().is_cpu() || g.scalar_type() != torch::kFloat || !g.is_contiguous() ||
                        g.requires_grad() || g.is_sparse())) {
      return false;
    }
  }
  return true;
}

}  // namespace

void clip_grad_norm(const std::vector<torch::Tensor>& params, double max_norm) {
  if (max_norm <= 0.0) return;
  if (raw_path(params)) {
    double total = 0.0;
    bool any = false;
    for (const auto& p : params) {
      const auto& g = p.grad();
      if (!g.defined()) continue;
      any = true;
      total += sum_squares(g.data_ptr<float>(), g.numel());
    }
    if (!any) return;
    const double coef = max_norm / (std::sqrt(total) + 1e-6);
    if (coef >= 1.0) return;
    for (const auto& p : params) {
      const auto& g = p.grad();
      if (g.defined()) scale(g.data_ptr<float>(), g.numel(), static_cast<float>(coef));
    }
    return;
  }
  std::vector<torch::Tensor> norms;
  for (const auto& p : params)
    if (p.grad().defined()) norms.push_back(p.grad().norm());
  if (norms.empty()) return;
  const auto total = torch::stack(norms).norm();
  const auto coef = (total + 1e-6).reciprocal().mul_(max_norm).clamp_max_(1.0);
  for (const auto& p : params)
    if (p.grad().defined()) p.mutable_grad().mul_(coef);
}

void set_grads_to_none(const std::vector<torch::Tensor>& params) {
  for (const auto& p : params) p.mutable_grad() = torch::Tensor();
}

void refuse_second_order(const char* what) {
  if (torch::GradMode::is_enabled()) {
    throw Error(fmt::format("{}: the fused pass is differentiable to first order only (a backward pass with "
                            "create_graph reached it)",
                            what));
  }
}

}  // namespace cdm::nn
