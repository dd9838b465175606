#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/nn/gemm.h"

using namespace cdm;

namespace {

// The backend for one test, restored afterwards.
class BackendScope {
 public:
  explicit BackendScope(nn::GemmBackend b) : saved_(nn::gemm_backend()) { nn::set_gemm_backend(b); }
  ~BackendScope() { nn::set_gemm_backend(saved_); }

 private:
  nn::GemmBackend saved_;
};

bool close(const torch::Tensor& a, const torch::Tensor& b, double tol = 1e-4) {
  return a.sizes() == b.sizes() && torch::allclose(a, b, tol, tol);
}

// Values, gradients and a second-order gradient (of the squared first-order gradient) of
// f(bias, a, b) against LibTorch's reference g with the same inputs.
template <class F, class G>
void expect_same_to_second_order(F f, G g, const torch::Tensor& bias, const torch::Tensor& a, const torch::Tensor& b) {
  auto run = [&](auto fn) {
    auto bi = bias.detach().clone().requires_grad_(true), ai = a.detach().clone().requires_grad_(true),
         bb = b.detach().clone().requires_grad_(true);
    const auto y = fn(bi, ai, bb);
    const auto w = torch::linspace(-1, 1, y.numel()).view(y.sizes());
    const auto grads = torch::autograd::grad({(y * w).sum()}, {bi, ai, bb}, {}, /*retain_graph=*/true,
                                             /*create_graph=*/true);
    const auto second = torch::autograd::grad({grads[1].pow(2).sum() + grads[2].pow(2).sum()}, {ai, bb});
    return std::vector<torch::Tensor>{y, grads[0], grads[1], grads[2], second[0], second[1]};
  };
  const auto got = run(f), want = run(g);
  const char* names[] = {"value", "d bias", "d a", "d b", "d² a", "d² b"};
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(close(got[i], want[i])) << names[i];
}

}  // namespace

TEST(Gemm, TheBuildHasOneDnnAndUsesItByDefault) {
  // The project's setup installs libdnnl-dev; a build without it would quietly lose the fast path.
  ASSERT_TRUE(nn::onednn_available());
  if (std::getenv("CDM_GEMM") != nullptr) GTEST_SKIP() << "CDM_GEMM is set in the environment";
  EXPECT_EQ(nn::gemm_backend(), nn::GemmBackend::onednn);
  EXPECT_EQ(nn::to_string(nn::gemm_backend()), "onednn");
}

TEST(Gemm, AnUnknownCdmGemmValueIsAnInputError) {
  const char* before = std::getenv("CDM_GEMM");
  const std::string saved = before == nullptr ? "" : before;
  setenv("CDM_GEMM", "fast", 1);
  try {
    nn::check_gemm_environment();
    ADD_FAILURE() << "no error for CDM_GEMM=fast";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("CDM_GEMM: unknown value 'fast'"), std::string::npos) << e.what();
  }
  setenv("CDM_GEMM", "libtorch", 1);
  EXPECT_NO_THROW(nn::check_gemm_environment());
  setenv("CDM_GEMM", "onednn", 1);
  EXPECT_NO_THROW(nn::check_gemm_environment());
  if (before == nullptr) {
    unsetenv("CDM_GEMM");
  } else {
    setenv("CDM_GEMM", saved.c_str(), 1);
  }
}

TEST(Gemm, TheRecorderHoldsEachProductAndTheReplayRunsThem) {
  BackendScope scope(nn::GemmBackend::onednn);
  seed_torch(5);
  const auto bias = torch::randn({3, 1, 4}), x = torch::randn({3, 8, 2}), w = torch::randn({3, 2, 4});
  std::vector<nn::GemmCall> calls;
  {
    nn::GemmRecorder outer;
    {
      nn::GemmRecorder inner;
      nn::bmm(x, w);
      ASSERT_EQ(inner.calls().size(), 1u);
    }
    auto wt = w.clone().requires_grad_(true);
    nn::baddbmm(bias, x, wt).sum().backward();  // forward, then dW = xᵀ·g
    calls = outer.calls();
  }
  ASSERT_EQ(calls.size(), 2u);  // the inner recorder's call is not the outer's
  EXPECT_EQ(calls[0].batch, 3);
  EXPECT_EQ(calls[0].m, 8);
  EXPECT_EQ(calls[0].n, 4);
  EXPECT_EQ(calls[0].k, 2);
  EXPECT_TRUE(calls[0].accumulate);
  EXPECT_EQ(calls[1].trans_a, 'T');
  EXPECT_EQ(calls[1].m, 2);
  EXPECT_EQ(calls[1].k, 8);
  EXPECT_FALSE(calls[1].accumulate);
  EXPECT_DOUBLE_EQ(nn::total_flops(calls), 2.0 * 3 * (8 * 4 * 2 + 2 * 4 * 8));
  nn::bmm(x, w);  // no recorder alive: nothing is recorded anywhere
  nn::GemmReplay replay(calls);
  EXPECT_NO_THROW(replay.run());
}

TEST(Gemm, BaddbmmEqualsLibTorchInValuesAndGradientsToSecondOrder) {
  seed_torch(0);
  const auto bias = torch::randn({5, 1, 7}), a = torch::randn({5, 9, 4}), b = torch::randn({5, 4, 7});
  expect_same_to_second_order([](auto bi, auto x, auto w) { return nn::baddbmm(bi, x, w); },
                              [](auto bi, auto x, auto w) { return torch::baddbmm(bi, x, w); }, bias, a, b);
}

TEST(Gemm, LinearEqualsLibTorchInValuesAndGradientsToSecondOrder) {
  seed_torch(1);
  const auto bias = torch::randn({6}), x = torch::randn({11, 3}), w = torch::randn({6, 3});
  expect_same_to_second_order([](auto bi, auto in, auto wt) { return nn::linear(in, wt, bi); },
                              [](auto bi, auto in, auto wt) { return torch::nn::functional::linear(in, wt, bi); },
                              bias, x, w);
  // Inputs with more leading dims are flattened and restored.
  const auto x3 = torch::randn({2, 4, 3});
  EXPECT_TRUE(close(nn::linear(x3, w, bias), torch::nn::functional::linear(x3, w, bias)));
}

TEST(Gemm, TransposedBroadcastAndStridedOperandsAndEmptySizes) {
  seed_torch(2);
  const auto a2 = torch::randn({6, 4});
  const auto a = a2.unsqueeze(0).expand({3, -1, -1});           // batch stride 0
  const auto bt = torch::randn({3, 5, 4}).transpose(1, 2);       // [3, 4, 5], transposed layout
  const auto sliced = torch::randn({3, 4, 10}).slice(2, 0, 10, 2);  // neither layout: copied
  EXPECT_TRUE(close(nn::bmm(a, bt), torch::bmm(a, bt)));
  EXPECT_TRUE(close(nn::bmm(a, sliced), torch::bmm(a, sliced)));
  EXPECT_TRUE(close(nn::mm(a2.t(), a2), torch::mm(a2.t(), a2)));
  // The gradient of an expanded operand sums over the batch, as autograd's expand does.
  auto leaf = a2.clone().requires_grad_(true);
  nn::bmm(leaf.unsqueeze(0).expand({3, -1, -1}), bt).sum().backward();
  auto ref = a2.clone().requires_grad_(true);
  torch::bmm(ref.unsqueeze(0).expand({3, -1, -1}), bt).sum().backward();
  EXPECT_TRUE(close(leaf.grad(), ref.grad()));
  // An empty inner size gives the bias; an empty batch an empty result.
  const auto bias = torch::randn({2, 1, 3});
  EXPECT_TRUE(close(nn::baddbmm(bias, torch::zeros({2, 4, 0}), torch::zeros({2, 0, 3})), bias.expand({2, 4, 3})));
  EXPECT_EQ(nn::bmm(torch::zeros({0, 4, 2}), torch::zeros({0, 2, 3})).sizes(), (std::vector<int64_t>{0, 4, 3}));
}

TEST(Gemm, LinearOutWritesIntoItsBufferAndLinearModuleIsATorchLinear) {
  seed_torch(3);
  const auto x = torch::randn({1, 8}), w = torch::randn({5, 8}), bias = torch::randn({5});
  auto out = torch::empty({1, 5});
  const auto* before = out.data_ptr<float>();
  nn::linear_out(out, x, w, bias);
  EXPECT_EQ(out.data_ptr<float>(), before);
  EXPECT_TRUE(close(out, torch::nn::functional::linear(x, w, bias)));

  nn::Linear layer(torch::nn::LinearOptions(8, 5));
  torch::nn::Sequential seq(layer);
  EXPECT_NE(seq[0]->as<torch::nn::Linear>(), nullptr);
  EXPECT_TRUE(close(seq->forward(x), torch::nn::functional::linear(x, layer->weight, layer->bias)));
  EXPECT_EQ(layer->named_parameters().keys(), (std::vector<std::string>{"weight", "bias"}));
}

TEST(Gemm, LibTorchBackendDoubleAndBadShapes) {
  BackendScope onednn(nn::GemmBackend::onednn);  // whatever CDM_GEMM says
  seed_torch(4);
  const auto a = torch::randn({2, 3, 4}), b = torch::randn({2, 4, 5});
  const auto fast = nn::bmm(a, b);
  {
    BackendScope scope(nn::GemmBackend::libtorch);
    EXPECT_EQ(nn::gemm_backend(), nn::GemmBackend::libtorch);
    EXPECT_TRUE(close(nn::bmm(a, b), fast));
  }
  EXPECT_EQ(nn::gemm_backend(), nn::GemmBackend::onednn);
  // float64 takes LibTorch's path (exact against its own bmm).
  EXPECT_TRUE(torch::equal(nn::bmm(a.to(torch::kDouble), b.to(torch::kDouble)),
                           torch::bmm(a.to(torch::kDouble), b.to(torch::kDouble))));
  EXPECT_THROW(nn::bmm(a, a), Error);
  EXPECT_THROW(nn::bmm(a[0], b[0]), Error);
  EXPECT_THROW(nn::bmm(a, torch::randn({3, 4, 5})), Error);
}

TEST(Gemm, FusedReluEqualsReluOfTheProductToSecondOrder) {
  BackendScope scope(nn::GemmBackend::onednn);
  seed_torch(11);
  const auto bias = torch::randn({3, 1, 6}), a = torch::randn({3, 5, 4}), b = torch::randn({3, 4, 6});
  expect_same_to_second_order([](auto bi, auto ai, auto bb) { return nn::baddbmm_relu(bi, ai, bb); },
                              [](auto bi, auto ai, auto bb) { return torch::relu(torch::baddbmm(bi, ai, bb)); }, bias,
                              a, b);
  const auto w = torch::randn({6, 4}), bl = torch::randn({6}), x = torch::randn({2, 5, 4});
  expect_same_to_second_order(
      [](auto bi, auto xi, auto wi) { return nn::linear_relu(xi, wi, bi); },
      [](auto bi, auto xi, auto wi) { return torch::relu(torch::nn::functional::linear(xi, wi, bi)); }, bl, x, w);
  // NaN stays NaN, as in torch::relu; the LibTorch backend gives the same.
  auto xn = x.clone();
  xn[0][0][0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(nn::linear_relu(xn, w, bl)[0][0].isnan().all().item<bool>());
  const auto fused = nn::linear_relu(x, w, bl);
  nn::set_gemm_backend(nn::GemmBackend::libtorch);
  EXPECT_TRUE(close(nn::linear_relu(x, w, bl), fused));
  EXPECT_TRUE(close(nn::baddbmm_relu(bias, a, b), torch::relu(torch::baddbmm(bias, a, b))));
}

// The raw-buffer sgemm on both backends: every transpose combination, leading dimensions wider than
// the matrices, alpha and beta (beta = 0 ignores a NaN already in C), against torch::mm.
TEST(Gemm, RawSgemmEqualsLibTorchOnBothBackendsForEveryLayout) {
  seed_torch(9);
  const int64_t m = 5, n = 7, k = 3, pad = 2;
  for (const auto backend : {nn::GemmBackend::onednn, nn::GemmBackend::libtorch}) {
    BackendScope scope(backend);
    for (const char ta : {'N', 'T'}) {
      for (const char tb : {'N', 'T'}) {
        // Stored matrices with padded rows: A is [m, k] ('N') or [k, m] ('T'), B is [k, n] or [n, k].
        const int64_t a_rows = ta == 'N' ? m : k, a_cols = ta == 'N' ? k : m;
        const int64_t b_rows = tb == 'N' ? k : n, b_cols = tb == 'N' ? n : k;
        const auto a_store = torch::randn({a_rows, a_cols + pad}), b_store = torch::randn({b_rows, b_cols + pad});
        const auto a = a_store.narrow(1, 0, a_cols), b = b_store.narrow(1, 0, b_cols);
        const auto op_a = ta == 'N' ? a : a.t(), op_b = tb == 'N' ? b : b.t();
        for (const float beta : {0.0f, 0.5f}) {
          auto c_store = torch::randn({m, n + pad});
          if (beta == 0.0f) c_store[0][0] = std::numeric_limits<float>::quiet_NaN();
          const auto want = 1.5 * torch::mm(op_a, op_b) + beta * (beta == 0.0f ? torch::zeros({m, n})
                                                                               : c_store.narrow(1, 0, n));
          nn::sgemm(ta, tb, m, n, k, 1.5f, a_store.data_ptr<float>(), a_cols + pad, b_store.data_ptr<float>(),
                    b_cols + pad, beta, c_store.data_ptr<float>(), n + pad);
          EXPECT_TRUE(close(c_store.narrow(1, 0, n), want)) << nn::to_string(backend) << " " << ta << tb << " beta "
                                                            << beta;
        }
      }
    }
  }
}
