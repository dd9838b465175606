#pragma once
// The matrix products of every network layer. On the CPU in float32 they run on oneDNN's sgemm,
// which picks its kernels for the processor it finds (AVX-512 where there is one). The rule, by
// measurement on both CPU kinds of the development machines (docs/performance.md): on an Intel
// Xeon with AVX-512 oneDNN is twice as fast as OpenBLAS held to its AVX2 kernels on the ensemble's
// shapes; on an AMD EPYC (Zen 3, AVX2) it is within 6 % of OpenBLAS's Zen kernels on the ensemble's
// shapes and 1.24x faster on SAC's (BM_GemmLibrary). Elsewhere (CUDA, float64, a build without
// oneDNN, CDM_GEMM=libtorch) they are LibTorch's bmm / baddbmm / linear (on the CPU: OpenBLAS).
// All are differentiable to any order: the backward passes are products of the same kind.

#include <string>
#include <vector>

#include <torch/torch.h>

namespace cdm::nn {

enum class GemmBackend { onednn, libtorch };

// The backend in use: oneDNN when the build has it, unless the environment variable
// CDM_GEMM=libtorch or set_gemm_backend chose LibTorch.
GemmBackend gemm_backend();
// Selects the backend for the process (the benchmarks compare the two). Selecting oneDNN in a
// build without it is an error.
void set_gemm_backend(GemmBackend backend);
// Whether this build has oneDNN's sgemm.
bool onednn_available();
std::string to_string(GemmBackend backend);
// Throws InputError when the environment variable CDM_GEMM is set to anything but `onednn` or
// `libtorch`, or to `onednn` in a build without it (the programs call it first).
void check_gemm_environment();

// a [M, P] · b [P, N] → [M, N]; either operand may be a transposed view.
torch::Tensor mm(const torch::Tensor& a, const torch::Tensor& b);
// a [K, M, P] · b [K, P, N] → [K, M, N]. Either operand may be a transposed view or broadcast over
// the batch (expand: stride 0); the result is contiguous.
torch::Tensor bmm(const torch::Tensor& a, const torch::Tensor& b);
// bias + a · b, with bias broadcastable to [K, M, N] ([K, 1, N] for per-member layers).
torch::Tensor baddbmm(const torch::Tensor& bias, const torch::Tensor& a, const torch::Tensor& b);
// x [..., in] · weightᵀ + bias with weight [out, in], bias [out]: torch::nn::functional::linear.
torch::Tensor linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);
// relu(baddbmm(...)) and relu(linear(...)) as one node (the ReLU applied in place to the product,
// its backward folded into the product's): equal in values and gradients of any order.
torch::Tensor baddbmm_relu(const torch::Tensor& bias, const torch::Tensor& a, const torch::Tensor& b);
torch::Tensor linear_relu(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);

// out ← bias + x · weightᵀ for x [B, in] into a preallocated out [B, out]; not differentiable (for
// the acting path under NoGradGuard).
void linear_out(torch::Tensor& out, const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);

// C [m, n] ← alpha · op(A) [m, k] · op(B) [k, n] + beta · C on row-major float32 CPU buffers (op: 'N' as
// stored, 'T' transposed; lda, ldb, ldc the leading dimensions as stored), for code that keeps its own
// buffers: oneDNN's sgemm on the oneDNN backend (recorded by GemmRecorder), LibTorch's addmm otherwise.
// beta = 0 ignores what C held.
void sgemm(char trans_a, char trans_b, int64_t m, int64_t n, int64_t k, float alpha, const float* a, int64_t lda,
           const float* b, int64_t ldb, float beta, float* c, int64_t ldc);

// One sgemm call of the oneDNN path: batch matrices C[m, n] = op(A)[m, k] · op(B)[k, n] (+ C).
struct GemmCall {
  char trans_a = 'N', trans_b = 'N';
  int64_t batch = 1, m = 0, n = 0, k = 0;
  bool accumulate = false;
  double flops() const { return 2.0 * static_cast<double>(batch * m * n * k); }
};

// Floating-point operations of the calls together.
double total_flops(const std::vector<GemmCall>& calls);

// Records the oneDNN products the calling thread makes while it lives (the benchmarks' floor:
// what one update asks of the GEMM kernels). Products on LibTorch's path are not recorded.
class GemmRecorder {
 public:
  GemmRecorder();
  ~GemmRecorder();
  GemmRecorder(const GemmRecorder&) = delete;
  GemmRecorder& operator=(const GemmRecorder&) = delete;
  const std::vector<GemmCall>& calls() const { return calls_; }

 private:
  std::vector<GemmCall> calls_;
  std::vector<GemmCall>* previous_;
};

// Runs recorded calls again on buffers of its own with oneDNN's sgemm: the same shapes, layouts
// and kernels without anything around them.
class GemmReplay {
 public:
  explicit GemmReplay(std::vector<GemmCall> calls);
  void run();

 private:
  std::vector<GemmCall> calls_;
  std::vector<float> a_, b_, c_;
};

// torch::nn::Linear whose forward is linear() above: the same parameters, names and initialisation,
// so code that finds layers with `as<torch::nn::Linear>()` and checkpoints see no difference.
class LinearImpl : public torch::nn::LinearImpl {
 public:
  using torch::nn::LinearImpl::LinearImpl;
  torch::Tensor forward(const torch::Tensor& x) { return nn::linear(x, weight, bias); }
};
TORCH_MODULE(Linear);

}  // namespace cdm::nn
