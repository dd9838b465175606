#include "cdm/nn/mlp.h"

#include "cdm/core/error.h"
#include "cdm/nn/fused_tangent.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/init.h"

namespace cdm::nn {

torch::nn::Sequential make_mlp(const MlpShape& shape) {
  if (shape.in <= 0 || shape.out <= 0) throw Error("make_mlp: input and output widths must be positive");
  torch::nn::Sequential seq;
  int64_t width = shape.in;
  auto add_linear = [&](int64_t out) {
    Linear lin(torch::nn::LinearOptions(width, out));
    xavier_uniform_(lin->weight, width, out);
    torch::NoGradGuard no_grad;
    lin->bias.zero_();
    seq->push_back(lin);
    width = out;
  };
  for (const int64_t h : shape.hidden) {
    if (h <= 0) throw Error("make_mlp: hidden widths must be positive");
    add_linear(h);
    if (shape.activation == Activation::tanh) {
      seq->push_back(torch::nn::Tanh());
    } else {
      seq->push_back(torch::nn::ReLU());
    }
  }
  add_linear(shape.out);
  return seq;
}

torch::Tensor mlp_forward(const torch::nn::Sequential& mlp, const torch::Tensor& x) {
  torch::Tensor h = x;
  auto& seq = *mlp.ptr();
  for (auto it = seq.begin(); it != seq.end(); ++it) {
    const auto* lin = it->ptr()->as<torch::nn::Linear>();
    const auto next = it + 1;
    if (lin != nullptr && lin->bias.defined() && next != seq.end() && next->ptr()->as<torch::nn::ReLU>() != nullptr) {
      h = nn::linear_relu(h, lin->weight, lin->bias);
      it = next;
    } else {
      h = it->forward(h);
    }
  }
  return h;
}

std::pair<torch::Tensor, torch::Tensor> mlp_forward_tangent(const torch::nn::Sequential& mlp, const torch::Tensor& x,
                                                            const torch::Tensor& dx) {
  // Linear layers with biases, each followed by at most one ReLU: the fused pass where it applies.
  std::vector<TangentMlpLayer> layers;
  bool linear_relu = true;
  for (const auto& child : mlp->children()) {
    if (const auto* lin = child->as<torch::nn::Linear>(); lin != nullptr && lin->bias.defined()) {
      layers.push_back({lin->weight, lin->bias, false});
    } else if (child->as<torch::nn::ReLU>() != nullptr && !layers.empty() && !layers.back().relu) {
      layers.back().relu = true;
    } else {
      linear_relu = false;
      break;
    }
  }
  if (linear_relu && mlp_tangent_supported(layers, x, dx)) return mlp_tangent(layers, x, dx);
  auto h = x, dh = dx;
  for (const auto& child : mlp->children()) {
    if (const auto* lin = child->as<torch::nn::Linear>()) {
      h = nn::linear(h, lin->weight, lin->bias);
      dh = nn::mm(dh, lin->weight.t());
    } else if (child->as<torch::nn::ReLU>() != nullptr) {
      h = torch::relu(h);
      dh = at::threshold_backward(dh, h, 0);
    } else {
      throw Error("mlp_forward_tangent: only Linear and ReLU layers are supported");
    }
  }
  return {h, dh};
}

const torch::Tensor& MlpWorkspace::forward(const torch::nn::Sequential& mlp, const torch::Tensor& x) {
  if (torch::GradMode::is_enabled()) throw Error("MlpWorkspace: the workspace pass is not differentiable");
  const auto children = mlp->children();
  size_t linear_layers = 0;
  for (const auto& child : children)
    if (child->as<torch::nn::Linear>() != nullptr) ++linear_layers;
  // Sized before any output is taken: a growing vector would move the outputs under `h`.
  if (outputs_.size() < linear_layers) outputs_.resize(linear_layers);
  const torch::Tensor* h = &x;
  size_t layer = 0;
  for (const auto& child : children) {
    if (const auto* lin = child->as<torch::nn::Linear>()) {
      auto& out = outputs_[layer++];
      const int64_t rows = h->size(0), width = lin->weight.size(0);
      if (!out.defined() || out.size(0) != rows || out.size(1) != width || out.scalar_type() != h->scalar_type() ||
          out.device() != h->device()) {
        out = torch::empty({rows, width}, h->options());
      }
      nn::linear_out(out, *h, lin->weight, lin->bias);
      h = &out;
    } else if (child->as<torch::nn::ReLU>() != nullptr && h != &x) {
      outputs_[layer - 1].relu_();
    } else {
      throw Error("MlpWorkspace: only Linear layers and ReLU after a Linear layer are supported");
    }
  }
  if (h == &x) throw Error("MlpWorkspace: the MLP has no Linear layer");
  return *h;
}

void orthogonal_init(torch::nn::Sequential& mlp, double hidden_gain, double out_gain) {
  torch::NoGradGuard no_grad;
  std::vector<torch::nn::LinearImpl*> layers;
  for (const auto& child : mlp->children()) {
    if (auto* lin = child->as<torch::nn::Linear>()) layers.push_back(lin);
  }
  for (size_t i = 0; i < layers.size(); ++i) {
    torch::nn::init::orthogonal_(layers[i]->weight, i + 1 == layers.size() ? out_gain : hidden_gain);
    layers[i]->bias.zero_();
  }
}

void copy_parameters(const torch::nn::Module& from, torch::nn::Module& to) {
  torch::NoGradGuard no_grad;
  const auto src = from.parameters(), dst = to.parameters();
  if (src.size() != dst.size()) throw Error("copy_parameters: modules differ in their parameters");
  for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
  const auto sb = from.buffers(), db = to.buffers();
  if (sb.size() != db.size()) throw Error("copy_parameters: modules differ in their buffers");
  for (size_t i = 0; i < sb.size(); ++i) db[i].copy_(sb[i]);
}

void polyak_update(const torch::nn::Module& source, torch::nn::Module& target, double tau) {
  torch::NoGradGuard no_grad;
  const auto src = source.parameters(), dst = target.parameters();
  if (src.size() != dst.size()) throw Error("polyak_update: modules differ in their parameters");
  for (size_t i = 0; i < src.size(); ++i) dst[i].lerp_(src[i], tau);
}

FrozenParameters::FrozenParameters(const torch::nn::Module& m) : params_(m.parameters()) {
  for (auto& p : params_) {
    saved_.push_back(p.requires_grad());
    p.set_requires_grad(false);
  }
}

FrozenParameters::~FrozenParameters() {
  for (size_t i = 0; i < params_.size(); ++i) params_[i].set_requires_grad(saved_[i]);
}

int64_t parameter_count(const torch::nn::Module& m) {
  int64_t n = 0;
  for (const auto& p : m.parameters()) n += p.numel();
  return n;
}

}  // namespace cdm::nn
