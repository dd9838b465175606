#pragma once
// The smallest and largest eigenvalues of symmetric matrices, with the gradient that uses only their
// eigenvectors: what a condition-number penalty needs, without the full decomposition's backward pass.

#include <torch/torch.h>

namespace cdm::nn {

// {λ_min, λ_max} of symmetric M [..., n, n] as [..., 2], reading the lower triangle (as
// torch::linalg_eigvalsh). Differentiable to first order: ∂λ/∂M = v vᵀ for the unit eigenvector v of
// λ (the gradient linalg_eigvalsh gives; at a repeated eigenvalue, for the eigenvector the solver
// returned). On CPU float32 and float64 one Eigen solve per matrix in M's precision, keeping two
// eigenvectors (a matrix that is not finite gives NaN); elsewhere torch::linalg_eigvalsh.
torch::Tensor extreme_eigenvalues(const torch::Tensor& M);

}  // namespace cdm::nn
