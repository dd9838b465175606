#include "baselines/learned_ccm/condition.h"

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::baselines {

void CcmConfig::visit(config::Visitor& v) {
  v.field("alpha", alpha, "contraction rate per step: A_cl W(x) A_cl^T - alpha^2 W(x') must be negative definite",
          config::open_closed(0, 1));
  v.field("margin", margin, "epsilon of the hinge on z^T (C + epsilon I) z (C3M's strictness margin)",
          config::at_least(0));
  v.field("directions", directions, "random unit directions z per state in each hinge", config::closed(1, 4096));
  v.field("beta", beta, "fixed weight of the condition hinge in the policy's loss; 0 disables the term",
          config::at_least(0));
  v.field("jacobian", jacobian,
          "the model in A_cl: the combined model sum_k softmax(w)_k f_k, or every member (hinge averaged)",
          {"combined", "members"});
}

ClosedLoopLinearization closed_loop_jacobian(const contraction::DynamicsTangent& f,
                                             const contraction::ControllerTangent& policy, const torch::Tensor& x) {
  if (!f || !policy) throw Error("closed_loop_jacobian: needs the forward-mode model and policy");
  if (x.dim() != 2) throw Error(fmt::format("closed_loop_jacobian: states must be [B, n], got {}", x.dim()));
  const int64_t b = x.size(0), n = x.size(1);
  // Row i·B + r holds state r with tangent e_i.
  const auto xs = x.unsqueeze(0).expand({n, b, n}).reshape({n * b, n});
  const auto dx = torch::eye(n, x.options()).unsqueeze(1).expand({n, b, n}).reshape({n * b, n});
  const auto [u, du] = policy(xs, dx);
  const auto [y, dy] = f(xs, u, dx, du);
  const int64_t k = y.size(0);
  if (y.dim() != 3 || y.size(1) != n * b || y.size(2) != n) {
    throw Error("closed_loop_jacobian: the model must return next states [K, B, n] of the state width");
  }
  ClosedLoopLinearization lin;
  lin.next_state = y.view({k, n, b, n}).select(1, 0);
  // dy[k, i, r, j] = ∂x'_j/∂x_i at state r.
  lin.jacobian = dy.view({k, n, b, n}).permute({0, 2, 3, 1});
  return lin;
}

torch::Tensor condition_matrix(const torch::Tensor& A, const torch::Tensor& W_now, const torch::Tensor& W_next,
                               double alpha) {
  const auto AWAt = torch::matmul(torch::matmul(A, W_now), A.transpose(-1, -2));
  return AWAt - alpha * alpha * W_next;
}

torch::Tensor random_directions(int64_t batch, int64_t count, int64_t n, const torch::TensorOptions& options) {
  const auto z = torch::randn({batch, count, n}, options);
  return z / z.norm(2, -1, /*keepdim=*/true).clamp_min(1e-12);
}

torch::Tensor positive_part_hinge(const torch::Tensor& S, const torch::Tensor& z, double shift) {
  // zᵀ S z for every member, state and direction: [K, B, D]; ‖z‖ = 1 makes zᵀ(shift·I)z = shift.
  const auto Sz = torch::matmul(S.unsqueeze(-3), z.unsqueeze(-1)).squeeze(-1);  // [K, B, D, n]
  const auto zSz = (Sz * z).sum(-1);
  return torch::relu(zSz + shift).mean();
}

CcmTerms ccm_terms(DualMetric& metric, const ClosedLoopLinearization& lin, const torch::Tensor& x,
                   const CcmConfig& c) {
  const int64_t b = x.size(0), n = x.size(1);
  const auto W_now = metric->forward(x);                  // [B, n, n]
  const auto W_next = metric->forward(lin.next_state);    // [K, B, n, n]
  CcmTerms t;
  t.condition = condition_matrix(lin.jacobian, W_now.unsqueeze(0), W_next, c.alpha);
  const auto z = random_directions(b, c.directions, n, x.options());
  t.condition_loss = positive_part_hinge(t.condition, z, c.margin);
  const auto eye = torch::eye(n, x.options());
  t.bound_loss = positive_part_hinge((W_now - metric->config().w_ub * eye).unsqueeze(0), z, 0.0);
  {
    torch::NoGradGuard no_grad;
    const auto top = torch::linalg_eigvalsh(t.condition.detach().to(torch::kDouble)).select(-1, n - 1);
    t.violation_fraction = top.ge(0.0).to(x.scalar_type()).mean();
  }
  return t;
}

}  // namespace cdm::baselines
