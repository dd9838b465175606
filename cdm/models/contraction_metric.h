#pragma once
// ContractionMetric: M(x) = L(x)L(x)ᵀ + εI from a softplus-Cholesky factor.
//
// An MLP maps the (normalised) state to n(n+1)/2 numbers z, placed in a lower-triangular L with
// diagonal softplus(z) + 0.01 and off-diagonal 0.1·tanh(z). With an upper bound m̄ > 0, L is scaled
// per state by min(1, sqrt((m̄ − ε)/‖L‖²_F)); since λ_max(LLᵀ) ≤ ‖L‖²_F this guarantees
// ε·I ⪯ M(x) ⪯ m̄·I, on by default (m̄ = 10): the policy cannot lower E_{t+1}/E_t by steering into
// states where M is small by more than the factor m̄/ε, and Theorem 2's M̄ is finite. The bound is
// on the Frobenius norm rather than the spectral norm σ_max(L)² because the energies never form M:
// ‖L‖²_F is one sum of squares of the packed entries (smooth, no decomposition), where σ_max
// would take an SVD per state and ensemble member at every energy; the price is a bound up to n
// times looser than needed (λ_max ≥ ‖L‖²_F/n), so the spectrum's largest value can end below m̄.

#include <vector>

#include <torch/torch.h>

#include "cdm/core/config.h"
#include "cdm/models/fused_metric_energy.h"

namespace cdm::models {

// Paper Section 4.2.1 / Appendix C.1: 2 × 128 ReLU, ε = 1e-3.
// Fields are documented once, in visit() (`cdm config --markdown`).
struct ContractionMetricConfig : config::Section {
  int hidden = 128;
  int layers = 2;
  double epsilon = 1e-3;
  double diag_offset = 0.01;
  double offdiag_scale = 0.1;
  double max_eigenvalue = 10.0;
  bool fixed_identity = false;
  void visit(config::Visitor& v) override;
  void validate() const override;
};

// Spectrum summary per state.
struct MetricSpectrum {
  torch::Tensor lambda_min;  // [B]
  torch::Tensor lambda_max;  // [B]
  torch::Tensor condition;   // [B], λ_max / λ_min
};

// ContractionMetricImpl::energies(): energies at the states and at the next states, the factor at the
// states (undefined for fixed_identity).
struct MetricEnergies {
  torch::Tensor now;         // [B]
  torch::Tensor next;        // [..] (next's batch shape)
  torch::Tensor factor_now;  // [B, n(n+1)/2]
};

class ContractionMetricImpl : public torch::nn::Module {
 public:
  ContractionMetricImpl(int64_t state_dim, const ContractionMetricConfig& config);

  // M(x) for states [.., n] → [.., n, n].
  torch::Tensor forward(const torch::Tensor& x);
  // The factor L(x), [.., n, n] (identity for fixed_identity).
  torch::Tensor factor(const torch::Tensor& x);
  // The energy ξᵀM(x)ξ = ‖L(x)ᵀξ‖² + ε‖ξ‖² of displacements xi at states x ([.., n] each) → [..],
  // without forming M.
  torch::Tensor energy(const torch::Tensor& x, const torch::Tensor& xi);
  // The energies at two sets of states in one pass: ξᵀM(x)ξ for x, xi [B, n] and δᵀM(x')δ for next,
  // delta [.., n] (the members' next states), with the packed factor L(x) [B, n(n+1)/2] for the
  // penalties on M(x) (metric_from_factor). Float32 CPU runs the fused kernel (fused_metric_energy.h);
  // elsewhere tensor operations. Differentiable to first order in every input and parameter.
  MetricEnergies energies(const torch::Tensor& x, const torch::Tensor& xi, const torch::Tensor& next,
                          const torch::Tensor& delta);
  // M = LLᵀ + εI from packed factors [.., n(n+1)/2] → [.., n, n].
  torch::Tensor metric_from_factor(const torch::Tensor& packed);
  // Eigenvalue summary of M(x) (no gradient).
  MetricSpectrum spectrum(const torch::Tensor& x);
  // Sets the input normalisation x ↦ (x − mean)/std used before the network; a coordinate of spread
  // below data::kConstantSpread is centred, not scaled (data::input_scale).
  void set_input_normalization(const torch::Tensor& mean, const torch::Tensor& std);

  int64_t state_dim() const { return n_; }
  const ContractionMetricConfig& config() const { return config_; }
  torch::Tensor in_mean, in_std;  // buffers [n]

 private:
  int64_t n_;
  ContractionMetricConfig config_;
  torch::nn::Sequential net_{nullptr};
  // The n(n+1)/2 entries of L below and on the diagonal (row-major), scaled by the spectrum bound.
  torch::Tensor packed_factor(const torch::Tensor& x);
  // ‖Lᵀξ‖² + ε‖ξ‖² from packed factors and displacements [.., n].
  torch::Tensor energy_from_factor(const torch::Tensor& packed, const torch::Tensor& xi);
  // L [.., n, n] from packed factors [.., n(n+1)/2].
  torch::Tensor unpack(const torch::Tensor& packed);
  void move_indices(const torch::Device& device);
  // The network and factor map as the fused kernel takes them; false where the network is not
  // Linear layers with ReLUs between them.
  bool fused_layers(MetricEnergyLayers& layers) const;
  void check_width(const torch::Tensor& x) const;

  // Positions of the packed entries: in the flattened L, their rows and columns, the diagonal ones.
  torch::Tensor tril_flat_, tril_row_, tril_col_, diag_mask_;
};
TORCH_MODULE(ContractionMetric);

// ξᵀ M ξ for M [.., n, n] and ξ [.., n] → [..].
torch::Tensor quadratic_form(const torch::Tensor& M, const torch::Tensor& xi);

}  // namespace cdm::models
