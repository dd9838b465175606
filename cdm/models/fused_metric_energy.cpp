#include "cdm/models/fused_metric_energy.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cdm/core/error.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/gradients.h"

namespace cdm::models {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

bool is_float_cpu(const torch::Tensor& t) {
  return t.defined() && t.scalar_type() == torch::kFloat && t.device().is_cpu();
}

// softplus with LibTorch's threshold (the identity above 20) and its derivative.
float thresholded_softplus(float z) { return z > 20.0f ? z : std::log1p(std::exp(z)); }
float softplus_slope(float z) {
  if (z > 20.0f) return 1.0f;
  const float e = std::exp(z);
  return e / (e + 1.0f);
}

// The factor map of one row: z [p] ↦ the entries of L (row-major lower triangle), the bound's scale and
// the energy of the displacement xi [n], given th = tanh(z) (computed for the whole batch by LibTorch's
// vectorised tanh: a scalar tanh per entry would cost more than the rest of the map at n = 17).
// Scratch: v [p] (entries before the bound), u [n] (Lᵀξ).
struct RowMap {
  int64_t n = 0;
  float diag_offset = 0.0f, offdiag_scale = 0.0f, epsilon = 0.0f, room = 0.0f;

  struct Row {
    float fro2 = 0.0f;  // ‖v‖²
    float q = 1.0f;     // sqrt(room/‖v‖²) (1 without a bound); the entries are scaled by min(q, 1)
    float scale = 1.0f;
    float energy = 0.0f;
  };

  Row forward(const float* z, const float* th, const float* xi, float* v, float* u) const {
    Row r;
    for (int64_t i = 0, t = 0; i < n; ++i) {
      for (int64_t j = 0; j <= i; ++j, ++t) {
        v[t] = i == j ? thresholded_softplus(z[t]) + diag_offset : offdiag_scale * th[t];
        r.fro2 += v[t] * v[t];
      }
    }
    if (room > 0.0f) {
      r.q = std::sqrt(room / r.fro2);
      r.scale = std::min(r.q, 1.0f);
    }
    std::fill(u, u + n, 0.0f);
    float norm2 = 0.0f;
    for (int64_t i = 0, t = 0; i < n; ++i) {
      norm2 += xi[i] * xi[i];
      for (int64_t j = 0; j <= i; ++j, ++t) u[j] += r.scale * v[t] * xi[i];
    }
    for (int64_t j = 0; j < n; ++j) r.energy += u[j] * u[j];
    r.energy += epsilon * norm2;
    return r;
  }

  // Gradients of the row: g_energy on its energy, g_factor [p] (or null) on its scaled entries; writes
  // g_z [p] and, where g_xi is not null, g_xi [n]. Recomputes the forward map into v and u.
  void backward(const float* z, const float* th, const float* xi, float g_energy, const float* g_factor, float* g_z,
                float* g_xi, float* v, float* u) const {
    const Row r = forward(z, th, xi, v, u);
    // With w = scale·v the entries of L: ∂E/∂w_ij = 2 u_j ξ_i, ∂E/∂ξ_i = 2 (Σ_j w_ij u_j + ε ξ_i).
    float g_scale = 0.0f;
    for (int64_t i = 0, t = 0; i < n; ++i) {
      float gx = epsilon * xi[i];
      for (int64_t j = 0; j <= i; ++j, ++t) {
        const float gw = 2.0f * g_energy * u[j] * xi[i] + (g_factor != nullptr ? g_factor[t] : 0.0f);
        gx += r.scale * v[t] * u[j];
        g_z[t] = gw;  // ∂/∂w for now, turned into ∂/∂z below
        g_scale += gw * v[t];
      }
      if (g_xi != nullptr) g_xi[i] = 2.0f * g_energy * gx;
    }
    // The bound's scale q = sqrt(room/‖v‖²) passes its gradient where q ≤ 1 (clamp_max's rule):
    // ∂q/∂v = −q·v/‖v‖².
    const bool through_bound = room > 0.0f && r.q <= 1.0f;
    for (int64_t i = 0, t = 0; i < n; ++i) {
      for (int64_t j = 0; j <= i; ++j, ++t) {
        float gv = r.scale * g_z[t];
        if (through_bound) gv -= g_scale * r.q * v[t] / r.fro2;
        const float slope = i == j ? softplus_slope(z[t]) : offdiag_scale * (1.0f - th[t] * th[t]);
        g_z[t] = gv * slope;
      }
    }
  }
};

RowMap row_map(const MetricEnergyLayers& L, int64_t n) {
  RowMap m;
  m.n = n;
  m.diag_offset = static_cast<float>(L.diag_offset);
  m.offdiag_scale = static_cast<float>(L.offdiag_scale);
  m.epsilon = static_cast<float>(L.epsilon);
  m.room = static_cast<float>(std::max(L.room, 0.0));
  return m;
}

struct Pass {
  FusedMetricEnergies out;
  std::vector<torch::Tensor> inputs;  // [T, in] per layer: the normalised states, then the hidden activations
  torch::Tensor z, th;                // [T, p]: the network's outputs and their tanh
};

// The network over the rows [x; next] (T = B + R of them), then the factor map of each row.
Pass run_forward(const MetricEnergyLayers& L, const torch::Tensor& x, const torch::Tensor& xi,
                 const torch::Tensor& next, const torch::Tensor& delta) {
  const int64_t B = x.size(0), R = next.size(0), T = B + R, n = x.size(1), p = n * (n + 1) / 2;
  Pass pass;
  auto h = torch::empty({T, n}, x.options());
  {
    float* hp = h.data_ptr<float>();
    const float* mean = L.in_mean.data_ptr<float>();
    const float* std = L.in_std.data_ptr<float>();
    const float* xp = x.data_ptr<float>();
    const float* np = next.data_ptr<float>();
    for (int64_t r = 0; r < T; ++r) {
      const float* src = r < B ? xp + r * n : np + (r - B) * n;
      for (int64_t c = 0; c < n; ++c) hp[r * n + c] = (src[c] - mean[c]) / std[c];
    }
  }
  const size_t layers = L.weight.size();
  for (size_t l = 0; l < layers; ++l) {
    const auto& w = L.weight[l];
    const int64_t out = w.size(0), in = w.size(1);
    auto z = torch::empty({T, out}, x.options());
    nn::sgemm('N', 'T', T, out, in, 1.0f, h.data_ptr<float>(), in, w.data_ptr<float>(), in, 0.0f, z.data_ptr<float>(),
              out);
    float* zp = z.data_ptr<float>();
    const float* bias = L.bias[l].data_ptr<float>();
    const bool relu = l + 1 < layers;
    for (int64_t r = 0; r < T; ++r) {
      float* row = zp + r * out;
      for (int64_t j = 0; j < out; ++j) {
        const float s = row[j] + bias[j];
        row[j] = relu && s <= 0.0f ? 0.0f : s;  // NaN passes, as torch::relu
      }
    }
    pass.inputs.push_back(h);
    h = z;
  }
  pass.z = h;
  pass.th = torch::tanh(h);
  const RowMap map = row_map(L, n);
  pass.out.now = torch::empty({B}, x.options());
  pass.out.next = torch::empty({R}, x.options());
  pass.out.factor_now = torch::empty({B, p}, x.options());
  std::vector<float> v(static_cast<size_t>(p)), u(static_cast<size_t>(n));
  const float* zp = h.data_ptr<float>();
  const float* thp = pass.th.data_ptr<float>();
  const float* xip = xi.data_ptr<float>();
  const float* dp = delta.data_ptr<float>();
  float* now = pass.out.now.data_ptr<float>();
  float* nxt = pass.out.next.data_ptr<float>();
  float* factor = pass.out.factor_now.data_ptr<float>();
  for (int64_t r = 0; r < T; ++r) {
    const bool at_x = r < B;
    const auto row = map.forward(zp + r * p, thp + r * p, at_x ? xip + r * n : dp + (r - B) * n, v.data(), u.data());
    if (at_x) {
      now[r] = row.energy;
      for (int64_t t = 0; t < p; ++t) factor[r * p + t] = row.scale * v[t];
    } else {
      nxt[r - B] = row.energy;
    }
  }
  return pass;
}

class MetricEnergyNode : public torch::autograd::Function<MetricEnergyNode> {
 public:
  static variable_list forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& xi,
                               const torch::Tensor& next, const torch::Tensor& delta, at::TensorList params,
                               const MetricEnergyLayers* layers, bool now_recorded) {
    auto pass = run_forward(*layers, x, xi, next, delta);
    // Where neither x, xi nor the parameters record a gradient (the stability term) the outputs at x
    // are constants, as the tensor operations would leave them.
    if (!now_recorded) ctx->mark_non_differentiable({pass.out.now, pass.out.factor_now});
    ctx->saved_data["weights"] = layers->weight;
    ctx->saved_data["inputs"] = pass.inputs;
    ctx->saved_data["z"] = pass.z;
    ctx->saved_data["th"] = pass.th;
    ctx->saved_data["xi"] = xi;
    ctx->saved_data["delta"] = delta;
    ctx->saved_data["in_std"] = layers->in_std;
    ctx->saved_data["diag_offset"] = layers->diag_offset;
    ctx->saved_data["offdiag_scale"] = layers->offdiag_scale;
    ctx->saved_data["epsilon"] = layers->epsilon;
    ctx->saved_data["room"] = layers->room;
    (void)params;  // the layers' weights and biases again, as inputs: autograd's edges to them
    return {pass.out.now, pass.out.next, pass.out.factor_now};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    nn::refuse_second_order("fused_metric_energy");
    const auto weights = ctx->saved_data["weights"].toTensorVector();
    const auto inputs = ctx->saved_data["inputs"].toTensorVector();
    const auto z = ctx->saved_data["z"].toTensor();
    const auto th = ctx->saved_data["th"].toTensor();
    const auto xi = ctx->saved_data["xi"].toTensor();
    const auto delta = ctx->saved_data["delta"].toTensor();
    const auto in_std = ctx->saved_data["in_std"].toTensor();
    MetricEnergyLayers map_params;  // the factor map's constants (the tensors are the saved ones above)
    map_params.diag_offset = ctx->saved_data["diag_offset"].toDouble();
    map_params.offdiag_scale = ctx->saved_data["offdiag_scale"].toDouble();
    map_params.epsilon = ctx->saved_data["epsilon"].toDouble();
    map_params.room = ctx->saved_data["room"].toDouble();
    const size_t layers = weights.size();
    const int64_t B = xi.size(0), R = delta.size(0), T = B + R, n = xi.size(1), p = z.size(1);
    const RowMap map = row_map(map_params, n);

    // Inputs: x, xi, next, delta, then each layer's weight and bias, then the layers' description and
    // now_recorded.
    variable_list out(4 + 2 * layers + 2);
    bool params_needed = false;
    for (size_t i = 0; i < 2 * layers; ++i) params_needed = params_needed || ctx->needs_input_grad(4 + i);
    // Rows [0, B) matter only for the parameters and x, xi; without those the pass starts at row B.
    const int64_t r0 = params_needed || ctx->needs_input_grad(0) || ctx->needs_input_grad(1) ? 0 : B;
    const int64_t rows = T - r0;

    const auto g_now_t = grads[0].defined() ? grads[0].contiguous() : torch::Tensor();
    const auto g_next_t = grads[1].defined() ? grads[1].contiguous() : torch::Tensor();
    const auto g_factor_t = grads[2].defined() ? grads[2].contiguous() : torch::Tensor();
    const float* g_now = g_now_t.defined() ? g_now_t.data_ptr<float>() : nullptr;
    const float* g_next = g_next_t.defined() ? g_next_t.data_ptr<float>() : nullptr;
    const float* g_factor = g_factor_t.defined() ? g_factor_t.data_ptr<float>() : nullptr;

    auto g = torch::empty({rows, p}, z.options());
    torch::Tensor g_xi = ctx->needs_input_grad(1) ? torch::empty({B, n}, z.options()) : torch::Tensor();
    torch::Tensor g_delta = ctx->needs_input_grad(3) ? torch::empty({R, n}, z.options()) : torch::Tensor();
    {
      std::vector<float> v(static_cast<size_t>(p)), u(static_cast<size_t>(n));
      const float* zp = z.data_ptr<float>();
      const float* thp = th.data_ptr<float>();
      const float* xip = xi.data_ptr<float>();
      const float* dp = delta.data_ptr<float>();
      float* gp = g.data_ptr<float>();
      for (int64_t r = r0; r < T; ++r) {
        const bool at_x = r < B;
        const float ge = at_x ? (g_now != nullptr ? g_now[r] : 0.0f) : (g_next != nullptr ? g_next[r - B] : 0.0f);
        const float* gf = at_x && g_factor != nullptr ? g_factor + r * p : nullptr;
        float* gd = nullptr;
        if (at_x && g_xi.defined()) gd = g_xi.data_ptr<float>() + r * n;
        if (!at_x && g_delta.defined()) gd = g_delta.data_ptr<float>() + (r - B) * n;
        map.backward(zp + r * p, thp + r * p, at_x ? xip + r * n : dp + (r - B) * n, ge, gf, gp + (r - r0) * p, gd,
                     v.data(), u.data());
      }
    }
    const bool states_needed = ctx->needs_input_grad(0) || ctx->needs_input_grad(2);
    for (size_t l = layers; l-- > 0;) {
      const auto& w = weights[l];
      const int64_t W = w.size(0), in = w.size(1);
      const float* h_in = inputs[l].data_ptr<float>() + r0 * in;
      if (ctx->needs_input_grad(4 + 2 * l)) {
        auto gw = torch::empty_like(w);
        nn::sgemm('T', 'N', W, in, rows, 1.0f, g.data_ptr<float>(), W, h_in, in, 0.0f, gw.data_ptr<float>(), in);
        out[4 + 2 * l] = gw;
      }
      if (ctx->needs_input_grad(5 + 2 * l)) out[5 + 2 * l] = g.sum(0);
      if (l == 0 && !states_needed) break;
      auto below = torch::empty({rows, in}, g.options());
      nn::sgemm('N', 'N', rows, in, W, 1.0f, g.data_ptr<float>(), W, w.data_ptr<float>(), in, 0.0f,
                below.data_ptr<float>(), in);
      if (l > 0) {
        // The ReLU below: gradient only where its output (this layer's input) is positive.
        float* bp = below.data_ptr<float>();
        for (int64_t i = 0; i < rows * in; ++i) bp[i] = h_in[i] > 0.0f ? bp[i] : 0.0f;
      }
      g = below;
    }
    if (states_needed) {
      // Through the normalisation (x − mean)/std.
      g = g / in_std;
      if (ctx->needs_input_grad(0)) out[0] = g.narrow(0, 0, B).contiguous();
      if (ctx->needs_input_grad(2)) out[2] = g.narrow(0, B - r0, R).contiguous();
    }
    out[1] = g_xi;
    out[3] = g_delta;
    return out;
  }
};

}  // namespace

bool fused_metric_energy_supported(const MetricEnergyLayers& L, const torch::Tensor& x, const torch::Tensor& xi,
                                   const torch::Tensor& next, const torch::Tensor& delta) {
  for (const auto* t : {&x, &xi, &next, &delta}) {
    if (!is_float_cpu(*t) || t->dim() != 2) return false;
  }
  const int64_t n = x.size(1);
  if (xi.sizes() != x.sizes() || delta.sizes() != next.sizes() || next.size(1) != n) return false;
  if (!is_float_cpu(L.in_mean) || !is_float_cpu(L.in_std) || L.in_mean.numel() != n || L.in_std.numel() != n ||
      !L.in_mean.is_contiguous() || !L.in_std.is_contiguous()) {
    return false;
  }
  if (L.weight.empty() || L.bias.size() != L.weight.size()) return false;
  int64_t width = n;
  for (size_t l = 0; l < L.weight.size(); ++l) {
    const auto &w = L.weight[l], &b = L.bias[l];
    if (!is_float_cpu(w) || !is_float_cpu(b) || !w.is_contiguous() || !b.is_contiguous() || w.dim() != 2 ||
        w.size(1) != width || b.dim() != 1 || b.size(0) != w.size(0)) {
      return false;
    }
    width = w.size(0);
  }
  return width == n * (n + 1) / 2;
}

FusedMetricEnergies fused_metric_energy(const MetricEnergyLayers& layers, const torch::Tensor& x,
                                        const torch::Tensor& xi, const torch::Tensor& next,
                                        const torch::Tensor& delta) {
  if (!fused_metric_energy_supported(layers, x, xi, next, delta)) {
    throw Error(
        fmt::format("fused_metric_energy: expects float32 CPU inputs x, xi [B, n] and next, delta [R, n] and "
                    "contiguous layers from n to n(n+1)/2 (got x {}, xi {}, next {}, delta {})",
                    fmt::join(x.sizes(), "x"), fmt::join(xi.sizes(), "x"), fmt::join(next.sizes(), "x"),
                    fmt::join(delta.sizes(), "x")));
  }
  const auto xc = x.contiguous(), xic = xi.contiguous(), nc = next.contiguous(), dc = delta.contiguous();
  bool now_recorded = xc.requires_grad() || xic.requires_grad();
  std::vector<torch::Tensor> params;
  for (size_t l = 0; l < layers.weight.size(); ++l) {
    params.push_back(layers.weight[l]);
    params.push_back(layers.bias[l]);
    now_recorded = now_recorded || layers.weight[l].requires_grad() || layers.bias[l].requires_grad();
  }
  if (torch::GradMode::is_enabled() && (now_recorded || nc.requires_grad() || dc.requires_grad())) {
    const auto out = MetricEnergyNode::apply(xc, xic, nc, dc, at::TensorList(params), &layers, now_recorded);
    return {out[0], out[1], out[2]};
  }
  torch::NoGradGuard no_grad;
  return run_forward(layers, xc, xic, nc, dc).out;
}

}  // namespace cdm::models
