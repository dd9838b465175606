#include "cdm/nn/fused_tangent.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cdm/core/error.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/gradients.h"
#include "cdm/nn/vector_path.h"

namespace cdm::nn {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

bool is_float_cpu(const torch::Tensor& t) {
  return t.defined() && t.scalar_type() == torch::kFloat && t.device().is_cpu();
}

// Inputs stacked per member: rows [0, B) the states, rows [B, 2B) the tangents; one block when the
// members share them.
torch::Tensor stack_streams(const torch::Tensor& h, const torch::Tensor& dh) {
  const bool shared = h.dim() == 2;
  const int64_t B = h.size(-2);
  auto x = torch::empty({shared ? 1 : h.size(0), 2 * B, h.size(-1)}, h.options());
  x.narrow(1, 0, B).copy_(shared ? h.unsqueeze(0) : h);
  x.narrow(1, B, B).copy_(shared ? dh.unsqueeze(0) : dh);
  return x;
}

// The loops, on restrict-qualified rows so that they vectorise (branch-free selects), each compiled
// for every vector path (cdm/nn/vector_path.h); the path's copy is a function of its own, where the
// restrict qualifiers hold.
CDM_VECTOR_BODY void add_row_body(float* __restrict row, const float* __restrict bias, int64_t W) {
  for (int64_t j = 0; j < W; ++j) row[j] += bias[j];
}
CDM_VECTOR_KERNEL(void, add_row, (float* __restrict row, const float* __restrict bias, int64_t W), (row, bias, W))

// A hidden layer's bias, affine map and ReLU on a primal row, the derivative's mask and scale on its
// tangent row; the factor applied to the tangent (the gate) kept for the backward pass. ReLU lets NaN
// through, and so does the gate (as torch::relu and threshold_backward); the tangent is multiplied
// by the gate, not selected, so a NaN tangent stays NaN where the unit is off.
template <bool kKeepGate>
CDM_VECTOR_BODY void activate_row_impl(float* __restrict primal, float* __restrict tangent, float* __restrict gate,
                                       const float* __restrict bias, const float* __restrict scale,
                                       const float* __restrict shift, int64_t W) {
  for (int64_t j = 0; j < W; ++j) {
    const float s = (primal[j] + bias[j]) * scale[j] + shift[j];
    const bool off = s <= 0.0f;
    const float g = off ? 0.0f : scale[j];
    primal[j] = off ? 0.0f : s;
    tangent[j] *= g;
    if constexpr (kKeepGate) gate[j] = g;
  }
}
CDM_VECTOR_BODY void activate_row_keep_body(float* __restrict primal, float* __restrict tangent,
                                            float* __restrict gate, const float* __restrict bias,
                                            const float* __restrict scale, const float* __restrict shift,
                                            int64_t W) {
  activate_row_impl<true>(primal, tangent, gate, bias, scale, shift, W);
}
CDM_VECTOR_BODY void activate_row_drop_body(float* __restrict primal, float* __restrict tangent,
                                            float* __restrict gate, const float* __restrict bias,
                                            const float* __restrict scale, const float* __restrict shift,
                                            int64_t W) {
  activate_row_impl<false>(primal, tangent, gate, bias, scale, shift, W);
}
CDM_VECTOR_KERNEL(void, activate_row_keep,
                  (float* __restrict primal, float* __restrict tangent, float* __restrict gate,
                   const float* __restrict bias, const float* __restrict scale, const float* __restrict shift,
                   int64_t W),
                  (primal, tangent, gate, bias, scale, shift, W))
CDM_VECTOR_KERNEL(void, activate_row_drop,
                  (float* __restrict primal, float* __restrict tangent, float* __restrict gate,
                   const float* __restrict bias, const float* __restrict scale, const float* __restrict shift,
                   int64_t W),
                  (primal, tangent, gate, bias, scale, shift, W))
template <bool kKeepGate>
void activate_row(float* primal, float* tangent, float* gate, const float* bias, const float* scale,
                  const float* shift, int64_t W) {
  if constexpr (kKeepGate) {
    activate_row_keep(primal, tangent, gate, bias, scale, shift, W);
  } else {
    activate_row_drop(primal, tangent, gate, bias, scale, shift, W);
  }
}

CDM_VECTOR_BODY void gate_rows_body(float* __restrict primal, float* __restrict tangent, const float* __restrict gate,
                                    int64_t W) {
  for (int64_t j = 0; j < W; ++j) {
    primal[j] *= gate[j];
    tangent[j] *= gate[j];
  }
}
CDM_VECTOR_KERNEL(void, gate_rows, (float* __restrict primal, float* __restrict tangent, const float* __restrict gate,
                                    int64_t W),
                  (primal, tangent, gate, W))

struct Pass {
  torch::Tensor y, dy;               // [K, B, out]
  std::vector<torch::Tensor> gates;  // [K, B, width] per hidden layer: scale where the pre-activation > 0, else 0
};

// One layer's products for every member: z_k = x_k · w_k (x [1 or K, R, in], w [K, in, out]) or, with
// transpose_w, z_k = x_k · w_kᵀ (w [K, out, in]).
torch::Tensor products(const torch::Tensor& x, const torch::Tensor& w, bool transpose_w) {
  const int64_t K = w.size(0), R = x.size(1), in = x.size(2);
  const int64_t out = transpose_w ? w.size(1) : w.size(2);
  auto z = torch::empty({K, R, out}, x.options());
  const float* xp = x.data_ptr<float>();
  const float* wp = w.data_ptr<float>();
  float* zp = z.data_ptr<float>();
  const int64_t x_stride = x.size(0) == 1 ? 0 : R * in;
  for (int64_t k = 0; k < K; ++k) {
    sgemm('N', transpose_w ? 'T' : 'N', R, out, in, 1.0f, xp + k * x_stride, in, wp + k * in * out,
          transpose_w ? in : out, 0.0f, zp + k * R * out, out);
  }
  return z;
}

Pass run_forward(const EnsembleTangentLayers& L, const torch::Tensor& h, const torch::Tensor& dh, bool keep_gates) {
  const int64_t B = h.size(-2);
  const size_t hidden = L.scale.size();
  Pass p;
  auto x = stack_streams(h, dh);
  for (size_t i = 0; i <= hidden; ++i) {
    auto z = products(x, L.weight[i], /*transpose_w=*/false);
    const int64_t K = z.size(0), W = z.size(2);
    const float* bias = L.bias[i].data_ptr<float>();
    if (i == hidden) {
      for (int64_t k = 0; k < K; ++k) {
        float* zk = z.data_ptr<float>() + k * 2 * B * W;
        for (int64_t r = 0; r < B; ++r) add_row(zk + r * W, bias + k * W, W);
      }
      p.y = z.narrow(1, 0, B).contiguous();
      p.dy = z.narrow(1, B, B).contiguous();
      break;
    }
    torch::Tensor gate = keep_gates ? torch::empty({K, B, W}, z.options()) : torch::Tensor();
    for (int64_t k = 0; k < K; ++k) {
      float* zk = z.data_ptr<float>() + k * 2 * B * W;
      const float* bk = bias + k * W;
      const float* sk = L.scale[i].data_ptr<float>() + k * W;
      const float* tk = L.shift[i].data_ptr<float>() + k * W;
      for (int64_t r = 0; r < B; ++r) {
        float* primal = zk + r * W;
        float* tangent = zk + (B + r) * W;
        if (keep_gates) {
          activate_row<true>(primal, tangent, gate.data_ptr<float>() + (k * B + r) * W, bk, sk, tk, W);
        } else {
          activate_row<false>(primal, tangent, nullptr, bk, sk, tk, W);
        }
      }
    }
    if (keep_gates) p.gates.push_back(gate);
    x = z;
  }
  return p;
}

// Scales rows r and B + r of g [K, 2B, W] by gate [K, B, W] row r.
void apply_gate(torch::Tensor& g, const torch::Tensor& gate) {
  const int64_t K = gate.size(0), B = gate.size(1), W = gate.size(2);
  for (int64_t k = 0; k < K; ++k) {
    float* gk = g.data_ptr<float>() + k * 2 * B * W;
    const float* ak = gate.data_ptr<float>() + k * B * W;
    for (int64_t r = 0; r < B; ++r) {
      gate_rows(gk + r * W, gk + (B + r) * W, ak + r * W, W);
    }
  }
}

class TangentNode : public torch::autograd::Function<TangentNode> {
 public:
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& h, const torch::Tensor& dh,
                               const EnsembleTangentLayers* layers) {
    auto p = run_forward(*layers, h, dh, /*keep_gates=*/true);
    ctx->saved_data["weights"] = layers->weight;
    ctx->saved_data["gates"] = p.gates;
    ctx->saved_data["shared"] = h.dim() == 2;
    return {p.y, p.dy};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    refuse_second_order("ensemble_tangent");
    const auto weights = ctx->saved_data["weights"].toTensorVector();
    const auto gates = ctx->saved_data["gates"].toTensorVector();
    const bool shared = ctx->saved_data["shared"].toBool();
    const int64_t K = weights[0].size(0);
    const auto& out_w = weights.back();
    const int64_t rows = grads[0].defined() ? grads[0].size(1) : grads[1].size(1);
    auto g = torch::zeros({K, 2 * rows, out_w.size(2)}, out_w.options());
    if (grads[0].defined()) g.narrow(1, 0, rows).copy_(grads[0]);
    if (grads[1].defined()) g.narrow(1, rows, rows).copy_(grads[1]);
    for (size_t i = weights.size(); i-- > 0;) {
      g = products(g, weights[i], /*transpose_w=*/true);
      if (i > 0) apply_gate(g, gates[i - 1]);
    }
    auto g_h = g.narrow(1, 0, rows), g_dh = g.narrow(1, rows, rows);
    if (shared) return {g_h.sum(0), g_dh.sum(0), torch::Tensor()};
    return {g_h.contiguous(), g_dh.contiguous(), torch::Tensor()};
  }
};

// The MLP's pass: the stacked input of every layer (for the weights' gradients) and the gates.
struct MlpPass {
  torch::Tensor y, dy;                // [B, out]
  std::vector<torch::Tensor> inputs;  // [2B, in] per layer
  std::vector<torch::Tensor> gates;   // [B, out] per layer (undefined without a ReLU)
};

MlpPass run_mlp_forward(const std::vector<TangentMlpLayer>& layers, const torch::Tensor& x, const torch::Tensor& dx,
                        bool keep) {
  const int64_t B = x.size(0);
  MlpPass p;
  auto h = stack_streams(x, dx).squeeze(0);  // [2B, in]
  for (const auto& layer : layers) {
    const int64_t in = layer.weight.size(1), W = layer.weight.size(0);
    auto z = torch::empty({2 * B, W}, h.options());
    sgemm('N', 'T', 2 * B, W, in, 1.0f, h.data_ptr<float>(), in, layer.weight.data_ptr<float>(), in, 0.0f,
          z.data_ptr<float>(), W);
    float* zp = z.data_ptr<float>();
    const float* bias = layer.bias.data_ptr<float>();
    torch::Tensor gate = keep && layer.relu ? torch::empty({B, W}, z.options()) : torch::Tensor();
    // A ReLU is the hidden layers' map with scale 1 and shift 0 (the gates are its 0/1 mask).
    const std::vector<float> ones(layer.relu ? W : 0, 1.0f), zeros(layer.relu ? W : 0, 0.0f);
    for (int64_t r = 0; r < B; ++r) {
      if (!layer.relu) {
        add_row(zp + r * W, bias, W);
      } else if (keep) {
        activate_row<true>(zp + r * W, zp + (B + r) * W, gate.data_ptr<float>() + r * W, bias, ones.data(),
                           zeros.data(), W);
      } else {
        activate_row<false>(zp + r * W, zp + (B + r) * W, nullptr, bias, ones.data(), zeros.data(), W);
      }
    }
    if (keep) {
      p.inputs.push_back(h);
      p.gates.push_back(gate);
    }
    h = z;
  }
  p.y = h.narrow(0, 0, B).contiguous();
  p.dy = h.narrow(0, B, B).contiguous();
  return p;
}

class MlpTangentNode : public torch::autograd::Function<MlpTangentNode> {
 public:
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& dx,
                               at::TensorList params, const std::vector<TangentMlpLayer>* layers) {
    auto p = run_mlp_forward(*layers, x, dx, /*keep=*/true);
    std::vector<torch::Tensor> weights;
    for (const auto& l : *layers) weights.push_back(l.weight);
    ctx->saved_data["weights"] = weights;
    ctx->saved_data["inputs"] = p.inputs;
    ctx->saved_data["gates"] = p.gates;
    (void)params;  // the layers' weights and biases again, as inputs: autograd's edges to them
    return {p.y, p.dy};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    refuse_second_order("mlp_tangent");
    const auto weights = ctx->saved_data["weights"].toTensorVector();
    const auto inputs = ctx->saved_data["inputs"].toTensorVector();
    const auto gates = ctx->saved_data["gates"].toTensorVector();
    const size_t L = weights.size();
    const int64_t B = inputs[0].size(0) / 2;
    auto g = torch::zeros({2 * B, weights.back().size(0)}, weights.back().options());
    if (grads[0].defined()) g.narrow(0, 0, B).copy_(grads[0]);
    if (grads[1].defined()) g.narrow(0, B, B).copy_(grads[1]);
    // Inputs: x, dx, then each layer's weight and bias, then the layers' description.
    variable_list out(2 + 2 * L + 1);
    const bool inputs_needed = ctx->needs_input_grad(0) || ctx->needs_input_grad(1);
    for (size_t i = L; i-- > 0;) {
      const auto& w = weights[i];
      const int64_t W = w.size(0), in = w.size(1);
      if (gates[i].defined()) {
        float* gp = g.data_ptr<float>();
        const float* ap = gates[i].data_ptr<float>();
        for (int64_t r = 0; r < B; ++r) gate_rows(gp + r * W, gp + (B + r) * W, ap + r * W, W);
      }
      if (ctx->needs_input_grad(2 + 2 * i)) {
        auto gw = torch::empty_like(w);
        sgemm('T', 'N', W, in, 2 * B, 1.0f, g.data_ptr<float>(), W, inputs[i].data_ptr<float>(), in, 0.0f,
              gw.data_ptr<float>(), in);
        out[2 + 2 * i] = gw;
      }
      if (ctx->needs_input_grad(3 + 2 * i)) out[3 + 2 * i] = g.narrow(0, 0, B).sum(0);
      if (i == 0 && !inputs_needed) break;
      auto next = torch::empty({2 * B, in}, g.options());
      sgemm('N', 'N', 2 * B, in, W, 1.0f, g.data_ptr<float>(), W, w.data_ptr<float>(), in, 0.0f,
            next.data_ptr<float>(), in);
      g = next;
    }
    if (inputs_needed) {
      out[0] = g.narrow(0, 0, B).contiguous();
      out[1] = g.narrow(0, B, B).contiguous();
    }
    return out;
  }
};

}  // namespace

bool mlp_tangent_supported(const std::vector<TangentMlpLayer>& layers, const torch::Tensor& x,
                           const torch::Tensor& dx) {
  if (layers.empty() || !is_float_cpu(x) || !is_float_cpu(dx) || x.dim() != 2 || x.sizes() != dx.sizes()) return false;
  int64_t width = x.size(1);
  for (const auto& l : layers) {
    if (!is_float_cpu(l.weight) || !is_float_cpu(l.bias) || !l.weight.is_contiguous() || !l.bias.is_contiguous() ||
        l.weight.dim() != 2 || l.weight.size(1) != width || l.bias.dim() != 1 || l.bias.size(0) != l.weight.size(0)) {
      return false;
    }
    width = l.weight.size(0);
  }
  return true;
}

std::pair<torch::Tensor, torch::Tensor> mlp_tangent(const std::vector<TangentMlpLayer>& layers, const torch::Tensor& x,
                                                    const torch::Tensor& dx) {
  if (!mlp_tangent_supported(layers, x, dx)) {
    throw Error(fmt::format("mlp_tangent: expects float32 CPU inputs [B, in] of equal shapes and contiguous layers "
                            "that chain (got x {}, dx {})",
                            fmt::join(x.sizes(), "x"), fmt::join(dx.sizes(), "x")));
  }
  const auto xc = x.contiguous(), dxc = dx.contiguous();
  bool recorded = xc.requires_grad() || dxc.requires_grad();
  std::vector<torch::Tensor> params;
  for (const auto& l : layers) {
    params.push_back(l.weight);
    params.push_back(l.bias);
    recorded = recorded || l.weight.requires_grad() || l.bias.requires_grad();
  }
  if (torch::GradMode::is_enabled() && recorded) {
    const auto out = MlpTangentNode::apply(xc, dxc, at::TensorList(params), &layers);
    return {out[0], out[1]};
  }
  torch::NoGradGuard no_grad;
  auto p = run_mlp_forward(layers, xc, dxc, /*keep=*/false);
  return {p.y, p.dy};
}

bool ensemble_tangent_supported(const EnsembleTangentLayers& L, const torch::Tensor& h, const torch::Tensor& dh) {
  if (!is_float_cpu(h) || !is_float_cpu(dh) || h.sizes() != dh.sizes()) return false;
  if (h.dim() != 2 && h.dim() != 3) return false;
  if (L.weight.empty() || L.bias.size() != L.weight.size() || L.scale.size() + 1 != L.weight.size() ||
      L.shift.size() != L.scale.size()) {
    return false;
  }
  const bool recording = torch::GradMode::is_enabled();
  const int64_t K = L.weight[0].size(0);
  if (h.dim() == 3 && h.size(0) != K) return false;
  int64_t width = h.size(-1);
  auto fits = [&](const torch::Tensor& t, int64_t w) {
    return is_float_cpu(t) && t.is_contiguous() && !(recording && t.requires_grad()) &&
           t.sizes() == torch::IntArrayRef{K, 1, w};
  };
  for (size_t i = 0; i < L.weight.size(); ++i) {
    const auto& w = L.weight[i];
    if (!is_float_cpu(w) || !w.is_contiguous() || (recording && w.requires_grad()) || w.dim() != 3 ||
        w.size(0) != K || w.size(1) != width) {
      return false;
    }
    width = w.size(2);
    if (!fits(L.bias[i], width)) return false;
    if (i < L.scale.size() && (!fits(L.scale[i], width) || !fits(L.shift[i], width))) return false;
  }
  return true;
}

std::pair<torch::Tensor, torch::Tensor> ensemble_tangent(const EnsembleTangentLayers& layers, const torch::Tensor& h,
                                                         const torch::Tensor& dh) {
  if (!ensemble_tangent_supported(layers, h, dh)) {
    throw Error(fmt::format("ensemble_tangent: expects float32 CPU inputs [B, in] or [K, B, in] of equal shapes and "
                            "contiguous constant layers that fit them (got h {}, dh {})",
                            fmt::join(h.sizes(), "x"), fmt::join(dh.sizes(), "x")));
  }
  const auto hc = h.contiguous(), dhc = dh.contiguous();
  if (torch::GradMode::is_enabled() && (h.requires_grad() || dh.requires_grad())) {
    const auto out = TangentNode::apply(hc, dhc, &layers);
    return {out[0], out[1]};
  }
  torch::NoGradGuard no_grad;
  auto p = run_forward(layers, hc, dhc, /*keep_gates=*/false);
  return {p.y, p.dy};
}

}  // namespace cdm::nn
