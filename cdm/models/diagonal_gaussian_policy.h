#pragma once
// Gaussian policy with a state-independent log standard deviation, as in the on-policy methods
// (PPO, TRPO, CPO): a = mean(obs) + exp(log_std)·ε, unsquashed; mean is a tanh MLP with orthogonal
// initialisation (hidden gain √2, output gain 0.01). Actions live in the policy's own space (the
// caller maps them onto the action box).

#include <utility>
#include <vector>

#include <torch/torch.h>

namespace cdm::models {

struct DiagonalGaussianPolicyOptions {
  int64_t obs_dim = 0;                  // observation width
  int64_t act_dim = 0;                  // action width
  std::vector<int64_t> hidden{64, 64};  // hidden widths (tanh)
  double init_log_std = 0.0;            // initial log standard deviation of every action
};

class DiagonalGaussianPolicyImpl : public torch::nn::Module {
 public:
  explicit DiagonalGaussianPolicyImpl(const DiagonalGaussianPolicyOptions& options);

  // The mean action [B, m].
  torch::Tensor mean(const torch::Tensor& obs);
  // Σ_j log N(act_j; mean_j, std_j²), [B].
  torch::Tensor log_prob(const torch::Tensor& obs, const torch::Tensor& act);
  // A sample and its log-density, drawn from LibTorch's generator, without gradient.
  std::pair<torch::Tensor, torch::Tensor> sample(const torch::Tensor& obs);
  // Entropy of the action distribution (the same in every state), a scalar.
  torch::Tensor entropy() const;

  // log-density of `act` under N(mean, exp(log_std)²), summed over the last dimension.
  static torch::Tensor gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                         const torch::Tensor& act);
  // KL(N(mean0, std0²) ‖ N(mean1, std1²)) per row, summed over the action dimensions, [B].
  static torch::Tensor kl(const torch::Tensor& mean0, const torch::Tensor& log_std0, const torch::Tensor& mean1,
                          const torch::Tensor& log_std1);

  torch::Tensor log_std;  // parameter [m]
  const DiagonalGaussianPolicyOptions& options() const { return options_; }

 private:
  DiagonalGaussianPolicyOptions options_;
  torch::nn::Sequential net_{nullptr};
};
TORCH_MODULE(DiagonalGaussianPolicy);

// A state-value network V(obs) [B]: a tanh MLP, orthogonal initialisation (gains √2, output 1).
class ValueNetworkImpl : public torch::nn::Module {
 public:
  ValueNetworkImpl(int64_t obs_dim, const std::vector<int64_t>& hidden);
  torch::Tensor forward(const torch::Tensor& obs);

 private:
  torch::nn::Sequential net_{nullptr};
};
TORCH_MODULE(ValueNetwork);

}  // namespace cdm::models
