#include "cdm/nn/ensemble_linear.h"

#include "cdm/nn/gemm.h"
#include "cdm/nn/init.h"

namespace cdm::nn {

EnsembleLinearImpl::EnsembleLinearImpl(int64_t members_, int64_t in_, int64_t out_)
    : members(members_), in(in_), out(out_) {
  weight = register_parameter("weight", torch::empty({members, in, out}));
  bias = register_parameter("bias", torch::zeros({members, 1, out}));
  reset_parameters();
}

void EnsembleLinearImpl::reset_parameters() {
  xavier_uniform_(weight, in, out);
  torch::NoGradGuard no_grad;
  bias.zero_();
}

torch::Tensor EnsembleLinearImpl::forward(const torch::Tensor& x) { return nn::baddbmm(bias, x, weight); }
torch::Tensor EnsembleLinearImpl::forward_relu(const torch::Tensor& x) { return nn::baddbmm_relu(bias, x, weight); }

}  // namespace cdm::nn
