#include "cdm/nn/gemm.h"

#include <ATen/ExpandUtils.h>
#include <algorithm>
#include <atomic>
#include <cstdlib>

#include "cdm/core/error.h"
#include "cdm/nn/vector_path.h"

#ifdef CDM_WITH_ONEDNN
#include <oneapi/dnnl/dnnl.h>
#endif

namespace cdm::nn {
namespace {

// oneDNN where the build has it, unless the environment sets CDM_GEMM=libtorch.
GemmBackend initial_backend() {
  const char* env = std::getenv("CDM_GEMM");
#ifdef CDM_WITH_ONEDNN
  if (env == nullptr || std::string(env) != "libtorch") return GemmBackend::onednn;
#endif
  (void)env;
  return GemmBackend::libtorch;
}
std::atomic<GemmBackend> g_backend{initial_backend()};

thread_local std::vector<GemmCall>* t_recorder = nullptr;

using torch::Tensor;
using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

bool use_onednn(const Tensor& a, const Tensor& b) {
  return g_backend.load(std::memory_order_relaxed) == GemmBackend::onednn && a.device().is_cpu() &&
         b.device().is_cpu() && a.scalar_type() == torch::kFloat && b.scalar_type() == torch::kFloat;
}

#ifdef CDM_WITH_ONEDNN
// A row-major matrix [rows, cols] as sgemm reads it: transposed or not, its leading dimension, and
// the distance between consecutive matrices of a batch (0 for one matrix shared by the batch).
struct MatrixView {
  const float* data;
  char trans;
  int64_t ld;
  int64_t batch_stride;
};

// Describes the last two dims of t (2-D or 3-D); false when neither they nor their transpose are
// row-major with unit stride (the caller copies such an operand).
bool describe(const Tensor& t, MatrixView& v) {
  const int64_t d = t.dim();
  const int64_t rows = t.size(d - 2), cols = t.size(d - 1);
  const int64_t sr = t.stride(d - 2), sc = t.stride(d - 1);
  v.data = t.data_ptr<float>();
  v.batch_stride = d == 3 && t.size(0) > 1 ? t.stride(0) : 0;
  if (sc == 1 && (rows <= 1 || sr >= cols)) {
    v.trans = 'N';
    v.ld = rows <= 1 ? std::max<int64_t>(cols, 1) : sr;
    return true;
  }
  if (sr == 1 && (cols <= 1 || sc >= rows)) {
    v.trans = 'T';
    v.ld = cols <= 1 ? std::max<int64_t>(rows, 1) : sc;
    return true;
  }
  return false;
}

MatrixView view_of(const Tensor& t, Tensor& keep) {
  MatrixView v{};
  if (describe(t, v)) return v;
  keep = t.contiguous();
  describe(keep, v);
  return v;
}

void onednn_sgemm(char ta, char tb, int64_t m, int64_t n, int64_t k, float alpha, const float* a, int64_t lda,
                  const float* b, int64_t ldb, float beta, float* c, int64_t ldc) {
  const dnnl_status_t status = dnnl_sgemm(ta, tb, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
  if (status != dnnl_success) throw Error("gemm: oneDNN's sgemm failed (status " + std::to_string(status) + ")");
}

// c [K, M, N] or [M, N] (contiguous) ← a · b + beta · c, matrix by matrix on oneDNN's sgemm.
void sgemm_into(const Tensor& a, const Tensor& b, Tensor& c, float beta) {
  const int64_t d = c.dim();
  const int64_t batch = d == 3 ? c.size(0) : 1;
  const int64_t m = c.size(d - 2), n = c.size(d - 1), k = a.size(a.dim() - 1);
  if (batch == 0 || m == 0 || n == 0) return;
  if (k == 0) {
    if (beta == 0.0f) c.zero_();
    return;
  }
  Tensor keep_a, keep_b;
  const MatrixView va = view_of(a, keep_a), vb = view_of(b, keep_b);
  float* out = c.data_ptr<float>();
  if (t_recorder != nullptr) t_recorder->push_back({va.trans, vb.trans, batch, m, n, k, beta != 0.0f});
  for (int64_t i = 0; i < batch; ++i) {
    onednn_sgemm(va.trans, vb.trans, m, n, k, 1.0f, va.data + i * va.batch_stride, va.ld, vb.data + i * vb.batch_stride,
                 vb.ld, beta, out + i * m * n, n);
  }
}
#else
void sgemm_into(const Tensor&, const Tensor&, Tensor&, float) { throw Error("gemm: this build has no oneDNN"); }
#endif

std::vector<int64_t> product_shape(const Tensor& a, const Tensor& b) {
  const int64_t d = a.dim();
  if (d != b.dim() || (d != 2 && d != 3)) throw Error("gemm: operands must both be 2-D or both 3-D");
  if (a.size(d - 1) != b.size(d - 2)) {
    throw Error("gemm: inner sizes differ (" + std::to_string(a.size(d - 1)) + " vs " + std::to_string(b.size(d - 2)) + ")");
  }
  if (d == 2) return {a.size(0), b.size(1)};
  if (a.size(0) != b.size(0)) throw Error("gemm: batch sizes differ");
  return {a.size(0), a.size(1), b.size(2)};
}

Tensor product(const Tensor& a, const Tensor& b);

// a · b as an autograd node whose backward is made of the same products.
class ProductFunction : public torch::autograd::Function<ProductFunction> {
 public:
  static Tensor forward(AutogradContext* ctx, const Tensor& a, const Tensor& b) {
    ctx->save_for_backward({a, b});
    auto c = torch::empty(product_shape(a, b), a.options());
    sgemm_into(a, b, c, 0.0f);
    return c;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto& g = grads[0];
    Tensor ga, gb;
    if (ctx->needs_input_grad(0)) ga = product(g, saved[1].transpose(-1, -2));
    if (ctx->needs_input_grad(1)) gb = product(saved[0].transpose(-1, -2), g);
    return {ga, gb};
  }
};

// relu in place, NaN kept (as torch::relu).
CDM_VECTOR_BODY void relu_in_place_body(float* __restrict x, int64_t n) {
  for (int64_t i = 0; i < n; ++i) x[i] = x[i] < 0.0f ? 0.0f : x[i];
}
CDM_VECTOR_KERNEL(void, relu_in_place, (float* __restrict x, int64_t n), (x, n))

// bias + a · b as one node, relu(bias + a · b) when `relu`: the result starts as the broadcast
// bias, sgemm accumulates into it and the ReLU is applied in place; its backward masks the incoming
// gradient with the saved output (threshold_backward, differentiable like ReLU's own backward).
class AffineFunction : public torch::autograd::Function<AffineFunction> {
 public:
  static Tensor forward(AutogradContext* ctx, const Tensor& bias, const Tensor& a, const Tensor& b, bool relu) {
    const auto shape = product_shape(a, b);
    auto c = torch::empty(shape, a.options());
    c.copy_(bias.expand(shape));
    sgemm_into(a, b, c, 1.0f);
    if (relu) relu_in_place(c.data_ptr<float>(), c.numel());
    ctx->save_for_backward(relu ? variable_list{a, b, c} : variable_list{a, b});
    ctx->saved_data["bias_shape"] = bias.sizes().vec();
    return c;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto g = saved.size() == 3 ? at::threshold_backward(grads[0], saved[2], 0) : grads[0];
    Tensor gbias, ga, gb;
    if (ctx->needs_input_grad(0)) gbias = at::sum_to(g, ctx->saved_data["bias_shape"].toIntVector());
    if (ctx->needs_input_grad(1)) ga = product(g, saved[1].transpose(-1, -2));
    if (ctx->needs_input_grad(2)) gb = product(saved[0].transpose(-1, -2), g);
    return {gbias, ga, gb, Tensor()};
  }
};

Tensor product(const Tensor& a, const Tensor& b) {
  if (!use_onednn(a, b)) return a.dim() == 2 ? torch::mm(a, b) : torch::bmm(a, b);
  return ProductFunction::apply(a, b);
}

}  // namespace

GemmRecorder::GemmRecorder() : previous_(t_recorder) { t_recorder = &calls_; }
GemmRecorder::~GemmRecorder() { t_recorder = previous_; }

double total_flops(const std::vector<GemmCall>& calls) {
  double total = 0;
  for (const auto& c : calls) total += c.flops();
  return total;
}

GemmReplay::GemmReplay(std::vector<GemmCall> calls) : calls_(std::move(calls)) {
  size_t a = 0, b = 0, c = 0;
  for (const auto& call : calls_) {
    a = std::max<size_t>(a, static_cast<size_t>(call.batch * call.m * call.k));
    b = std::max<size_t>(b, static_cast<size_t>(call.batch * call.k * call.n));
    c = std::max<size_t>(c, static_cast<size_t>(call.batch * call.m * call.n));
  }
  a_.assign(a, 0.5f);
  b_.assign(b, 0.25f);
  c_.assign(c, 0.0f);
}

void GemmReplay::run() {
#ifdef CDM_WITH_ONEDNN
  for (const auto& call : calls_) {
    const int64_t lda = call.trans_a == 'N' ? call.k : call.m, ldb = call.trans_b == 'N' ? call.n : call.k;
    for (int64_t i = 0; i < call.batch; ++i) {
      dnnl_sgemm(call.trans_a, call.trans_b, call.m, call.n, call.k, 1.0f, a_.data() + i * call.m * call.k, lda,
                 b_.data() + i * call.k * call.n, ldb, call.accumulate ? 1.0f : 0.0f, c_.data() + i * call.m * call.n,
                 call.n);
    }
  }
#else
  if (!calls_.empty()) throw Error("gemm: this build has no oneDNN");
#endif
}

GemmBackend gemm_backend() { return g_backend.load(); }

void set_gemm_backend(GemmBackend backend) {
  if (backend == GemmBackend::onednn && !onednn_available()) throw Error("gemm: this build has no oneDNN");
  g_backend.store(backend);
}

bool onednn_available() {
#ifdef CDM_WITH_ONEDNN
  return true;
#else
  return false;
#endif
}

void check_gemm_environment() {
  const char* env = std::getenv("CDM_GEMM");
  if (env == nullptr) return;
  const std::string value(env);
  if (value == "libtorch") return;
  if (value == "onednn") {
    if (!onednn_available()) throw InputError("CDM_GEMM=onednn: this build has no oneDNN (install libdnnl-dev and rebuild)");
    return;
  }
  throw InputError("CDM_GEMM: unknown value '" + value + "' (expected onednn or libtorch)");
}

std::string to_string(GemmBackend backend) { return backend == GemmBackend::onednn ? "onednn" : "libtorch"; }

Tensor mm(const Tensor& a, const Tensor& b) {
  if (a.dim() != 2 || b.dim() != 2) throw Error("mm: operands must be 2-D");
  return product(a, b);
}

Tensor bmm(const Tensor& a, const Tensor& b) {
  if (a.dim() != 3 || b.dim() != 3) throw Error("bmm: operands must be 3-D");
  return product(a, b);
}

namespace {

Tensor affine(const Tensor& bias, const Tensor& a, const Tensor& b, bool relu) {
  if (a.dim() != 3 || b.dim() != 3) throw Error("baddbmm: operands must be 3-D");
  if (!use_onednn(a, b) || bias.scalar_type() != torch::kFloat || !bias.device().is_cpu()) {
    const auto y = torch::baddbmm(bias, a, b);
    return relu ? torch::relu(y) : y;
  }
  return AffineFunction::apply(bias, a, b, relu);
}

Tensor linear_layer(const Tensor& x, const Tensor& weight, const Tensor& bias, bool relu) {
  if (!use_onednn(x, weight) || bias.scalar_type() != torch::kFloat || !bias.device().is_cpu()) {
    const auto y = torch::nn::functional::linear(x, weight, bias);
    return relu ? torch::relu(y) : y;
  }
  if (x.dim() == 2) return AffineFunction::apply(bias, x, weight.t(), relu);
  auto shape = x.sizes().vec();
  shape.back() = weight.size(0);
  return AffineFunction::apply(bias, x.reshape({-1, x.size(-1)}), weight.t(), relu).view(shape);
}

}  // namespace

Tensor baddbmm(const Tensor& bias, const Tensor& a, const Tensor& b) { return affine(bias, a, b, false); }
Tensor baddbmm_relu(const Tensor& bias, const Tensor& a, const Tensor& b) { return affine(bias, a, b, true); }
Tensor linear(const Tensor& x, const Tensor& weight, const Tensor& bias) { return linear_layer(x, weight, bias, false); }
Tensor linear_relu(const Tensor& x, const Tensor& weight, const Tensor& bias) {
  return linear_layer(x, weight, bias, true);
}

void linear_out(Tensor& out, const Tensor& x, const Tensor& weight, const Tensor& bias) {
  if (!use_onednn(x, weight) || x.dim() != 2 || !out.is_contiguous()) {
    torch::addmm_out(out, bias, x, weight.t());
    return;
  }
  out.copy_(bias.expand_as(out));
  sgemm_into(x, weight.t(), out, 1.0f);
}

void sgemm(char trans_a, char trans_b, int64_t m, int64_t n, int64_t k, float alpha, const float* a, int64_t lda,
           const float* b, int64_t ldb, float beta, float* c, int64_t ldc) {
  if (m <= 0 || n <= 0) return;
#ifdef CDM_WITH_ONEDNN
  if (g_backend.load(std::memory_order_relaxed) == GemmBackend::onednn) {
    if (t_recorder != nullptr) t_recorder->push_back({trans_a, trans_b, 1, m, n, k, beta != 0.0f});
    onednn_sgemm(trans_a, trans_b, m, n, k, alpha, a, lda, b, ldb, beta, c, ldc);
    return;
  }
#endif
  // LibTorch's BLAS on views of the buffers (beta = 0 ignores what C held, as BLAS does).
  auto view = [](const float* p, char trans, int64_t rows, int64_t cols, int64_t ld) {
    auto* data = const_cast<float*>(p);
    if (trans == 'N') return torch::from_blob(data, {rows, cols}, {ld, 1}, torch::kFloat);
    return torch::from_blob(data, {cols, rows}, {ld, 1}, torch::kFloat).t();
  };
  auto out = torch::from_blob(c, {m, n}, {ldc, 1}, torch::kFloat);
  if (k <= 0) {
    beta == 0.0f ? out.zero_() : out.mul_(beta);
    return;
  }
  torch::addmm_out(out, out, view(a, trans_a, m, k, lda), view(b, trans_b, k, n, ldb), beta, alpha);
}

}  // namespace cdm::nn
