#include "cdm/nn/extreme_eigenvalues.h"

#include <algorithm>
#include <limits>

#include <Eigen/Eigenvalues>

#include "cdm/core/error.h"

namespace cdm::nn {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// Per matrix of m [N, n, n] (contiguous, row-major): λ_min, λ_max into values [N, 2] and, where
// vectors is defined, their unit eigenvectors into vectors [N, 2, n].
template <typename T>
void solve(const torch::Tensor& m, torch::Tensor& values, torch::Tensor* vectors) {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int64_t N = m.size(0), n = m.size(1);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>> solver(n);
  const T* mp = m.data_ptr<T>();
  T* vp = values.data_ptr<T>();
  T* ep = vectors != nullptr ? vectors->data_ptr<T>() : nullptr;
  for (int64_t i = 0; i < N; ++i) {
    // The solver reads the lower triangle, as linalg_eigvalsh does.
    const Matrix a = Eigen::Map<const Matrix>(mp + i * n * n, n, n);
    solver.compute(a, ep != nullptr ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);
    if (solver.info() != Eigen::Success) {
      // A matrix with NaN or infinite entries: NaN results, so that the training's finiteness checks name
      // the loss they reach.
      const T nan = std::numeric_limits<T>::quiet_NaN();
      vp[2 * i] = vp[2 * i + 1] = nan;
      if (ep != nullptr) std::fill(ep + 2 * i * n, ep + (2 * i + 2) * n, nan);
      continue;
    }
    vp[2 * i] = solver.eigenvalues()(0);
    vp[2 * i + 1] = solver.eigenvalues()(n - 1);
    if (ep != nullptr) {
      for (int64_t j = 0; j < n; ++j) {
        ep[(2 * i) * n + j] = solver.eigenvectors()(j, 0);
        ep[(2 * i + 1) * n + j] = solver.eigenvectors()(j, n - 1);
      }
    }
  }
}

void solve_any(const torch::Tensor& m, torch::Tensor& values, torch::Tensor* vectors) {
  if (m.scalar_type() == torch::kDouble) {
    solve<double>(m, values, vectors);
  } else {
    solve<float>(m, values, vectors);
  }
}

class ExtremeEigenvaluesFunction : public torch::autograd::Function<ExtremeEigenvaluesFunction> {
 public:
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& M) {
    const int64_t n = M.size(-1);
    const auto m = M.reshape({-1, n, n}).contiguous();
    auto values = torch::empty({m.size(0), 2}, m.options());
    auto vectors = torch::empty({m.size(0), 2, n}, m.options());
    solve_any(m, values, &vectors);
    ctx->save_for_backward({vectors});
    ctx->saved_data["shape"] = M.sizes().vec();
    auto shape = M.sizes().vec();
    shape.pop_back();
    shape.back() = 2;
    return {values.view(shape)};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto vectors = ctx->get_saved_variables()[0];  // [N, 2, n]
    const auto shape = ctx->saved_data["shape"].toIntVector();
    const auto g = grads[0].reshape({-1, 2, 1});         // [N, 2, 1]
    // Σ_i g_i v_i v_iᵀ over the two eigenpairs.
    const auto gM = torch::matmul((vectors * g).transpose(1, 2), vectors);
    return {gM.view(shape)};
  }
};

}  // namespace

torch::Tensor extreme_eigenvalues(const torch::Tensor& M) {
  if (M.dim() < 2 || M.size(-1) != M.size(-2) || M.size(-1) < 1) {
    throw Error("extreme_eigenvalues: expects square matrices [..., n, n]");
  }
  const bool eigen = M.device().is_cpu() && (M.scalar_type() == torch::kFloat || M.scalar_type() == torch::kDouble);
  if (!eigen) {
    const auto eig = torch::linalg_eigvalsh(M);
    return torch::stack({eig.select(-1, 0), eig.select(-1, M.size(-1) - 1)}, -1);
  }
  if (torch::GradMode::is_enabled() && M.requires_grad()) return ExtremeEigenvaluesFunction::apply(M)[0];
  torch::NoGradGuard no_grad;
  const int64_t n = M.size(-1);
  const auto m = M.reshape({-1, n, n}).contiguous();
  auto values = torch::empty({m.size(0), 2}, m.options());
  solve_any(m, values, nullptr);
  auto shape = M.sizes().vec();
  shape.pop_back();
  shape.back() = 2;
  return values.view(shape);
}

}  // namespace cdm::nn
