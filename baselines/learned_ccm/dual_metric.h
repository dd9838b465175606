#pragma once
// DualMetric: C3M's dual contraction metric W(x) = A(x)ᵀA(x) + w_lb·I (Sun, Jha, Fan 2020).
//
// A tanh MLP maps the (normalised) state to the n² entries of A(x). W is the inverse of the
// contraction metric M = W⁻¹: its spectrum is ≥ w_lb by construction, and the upper bound
// W ⪯ w_ub·I is not built in but learned, as in C3M, through the hinge of bound_loss() (C3M's
// settings give a condition number w_ub/w_lb ≤ 100).

#include <torch/torch.h>

#include "cdm/core/config.h"
#include "cdm/models/contraction_metric.h"

namespace cdm::baselines {

// C3M's networks: 1 × 128 tanh, w_lb = 0.1 and w_ub = 10.
// Fields are documented once, in visit() (`cdm config --markdown`).
struct DualMetricConfig : config::Section {
  int hidden = 128;
  int layers = 1;
  double w_lb = 0.1;
  double w_ub = 10.0;
  void visit(config::Visitor& v) override;
  void validate() const override;
};

class DualMetricImpl : public torch::nn::Module {
 public:
  DualMetricImpl(int64_t state_dim, const DualMetricConfig& config);

  // W(x) for states [.., n] → [.., n, n], exactly symmetric.
  torch::Tensor forward(const torch::Tensor& x);
  // The factor A(x), [.., n, n].
  torch::Tensor factor(const torch::Tensor& x);
  // Eigenvalue summary of W(x) (no gradient).
  models::MetricSpectrum spectrum(const torch::Tensor& x);
  // Sets the input normalisation x ↦ (x − mean)/std used before the network.
  void set_input_normalization(const torch::Tensor& mean, const torch::Tensor& std);

  int64_t state_dim() const { return n_; }
  const DualMetricConfig& config() const { return config_; }
  torch::Tensor in_mean, in_std;  // buffers [n]

 private:
  void check_width(const torch::Tensor& x) const;

  int64_t n_;
  DualMetricConfig config_;
  torch::nn::Sequential net_{nullptr};
};
TORCH_MODULE(DualMetric);

}  // namespace cdm::baselines
