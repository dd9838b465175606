#pragma once
// Two Q networks Q_1, Q_2(obs, act) evaluated as one 2-member batched MLP.

#include <vector>

#include <torch/torch.h>

#include "cdm/nn/ensemble_linear.h"

namespace cdm::models {

// Architecture of the twin critic (paper Section 7.1.3: 2 × 256 ReLU).
struct TwinQOptions {
  int64_t obs_dim = 0;                    // observation width
  int64_t act_dim = 0;                    // action width
  std::vector<int64_t> hidden{256, 256};  // hidden widths of each critic
};

class TwinQImpl : public torch::nn::Module {
 public:
  explicit TwinQImpl(const TwinQOptions& options);
  // Both critics' values, [2, B].
  torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& act);
  // min(Q_1, Q_2), [B].
  torch::Tensor min_q(const torch::Tensor& obs, const torch::Tensor& act);
  const TwinQOptions& options() const { return options_; }

 private:
  TwinQOptions options_;
  std::vector<nn::EnsembleLinear> layers_;
};
TORCH_MODULE(TwinQ);

}  // namespace cdm::models
