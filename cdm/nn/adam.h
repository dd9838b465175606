#pragma once
// Adam (Kingma & Ba 2015), the optimiser of every learner: torch::optim::Adam's update (bias
// corrections, ε outside the square root, L2 weight decay added to the gradient, no AMSGrad) with
// one step count for the group. Contiguous float32 CPU parameters are updated in one fused pass
// each (AVX2 + FMA on the avx2 and avx512 vector paths, cdm/nn/vector_path.h); others with tensor
// ops. Values agree with torch::optim::Adam within float rounding (tests/nn/adam_test.cpp).

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace cdm::nn {

struct AdamOptions {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  double weight_decay = 0.0;
};

class Adam {
 public:
  Adam(std::vector<torch::Tensor> params, const AdamOptions& options);

  // One step on every parameter that has a gradient.
  void step();
  // Sets every gradient to undefined (the next backward allocates it anew).
  void zero_grad();
  int64_t steps() const { return steps_; }
  // Changes the learning rate of the following steps (learning-rate schedules).
  void set_lr(double lr) { options_.lr = lr; }
  double lr() const { return options_.lr; }
  const std::vector<torch::Tensor>& parameters() const { return params_; }

  // The step count and both moments of every parameter.
  void save(torch::serialize::OutputArchive& archive) const;

  // Reading checks everything first; commit() then installs it, so that a failed read (of this or of
  // a sibling's state) changes nothing.
  struct State {
    int64_t steps = 0;
    std::vector<torch::Tensor> exp_avg, exp_avg_sq;
  };
  // Reads what save() wrote; a missing entry or a moment of another shape throws cdm::Error naming
  // `what`.
  State read(torch::serialize::InputArchive& archive, const std::string& what) const;
  void commit(State state);
  // read() then commit().
  void load(torch::serialize::InputArchive& archive, const std::string& what);

 private:
  std::vector<torch::Tensor> params_, exp_avg_, exp_avg_sq_;
  AdamOptions options_;
  int64_t steps_ = 0;
};

}  // namespace cdm::nn
