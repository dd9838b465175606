// The vector paths of the hand-written loops give the baseline path's results: on the AVX2 path bit
// for bit for the element-wise loops and the fixed-lane reduction of gradient clipping, on the AVX-512
// path within float rounding (its copies fuse multiply-adds), and within float rounding for Adam (its
// AVX2 kernel fuses multiply-adds: relative 1e-6 after five steps). Paths this processor
// lacks are left out, and the test says so (an AVX2-only machine checks avx2 against the baseline;
// an AVX-512 machine all three).

#include <cstdlib>
#include <functional>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/nn/adam.h"
#include "cdm/nn/batch_norm_relu_dropout.h"
#include "cdm/nn/fused_tangent.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/gradients.h"
#include "cdm/nn/vector_path.h"
#include "tests/support/error_of.h"

using namespace cdm;
using nn::VectorPath;
using ::testing::HasSubstr;

namespace {

// Restores the process's path when a test ends.
struct PathGuard {
  VectorPath saved = nn::vector_path();
  ~PathGuard() { nn::set_vector_path(saved); }
};

// Runs `compute` on the baseline path, then on every other path this processor runs, and hands
// each result with the baseline's to `check`.
void on_every_path(const std::function<std::vector<torch::Tensor>()>& compute,
                   const std::function<void(const std::vector<torch::Tensor>&, const std::vector<torch::Tensor>&,
                                            VectorPath)>& check) {
  PathGuard guard;
  nn::set_vector_path(VectorPath::baseline);
  const auto reference = compute();
  int others = 0;
  for (const auto path : {VectorPath::avx2, VectorPath::avx512}) {
    if (!nn::vector_path_supported(path)) {
      std::cout << "[ note ] this processor has no " << nn::to_string(path) << " path; not compared\n";
      continue;
    }
    nn::set_vector_path(path);
    check(reference, compute(), path);
    ++others;
  }
  if (others == 0) std::cout << "[ note ] only the baseline path runs here\n";
}

// The AVX2 copies give the baseline's values bit for bit. The AVX-512 copies may differ in the last
// bits: AVX-512F brings fused multiply-adds, which GCC contracts a·b + c into (one rounding instead of
// two), so they are held to float rounding: relative 1e-5 with an absolute floor of 1e-6 for
// values near 0.
void expect_equal(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b, VectorPath path) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    if (path == VectorPath::avx512) {
      EXPECT_TRUE(torch::allclose(a[i], b[i], 1e-5, 1e-6))
          << "output " << i << " differs on the avx512 path by up to " << (a[i] - b[i]).abs().max().item<double>();
    } else {
      EXPECT_TRUE(torch::equal(a[i], b[i])) << "output " << i << " differs on the " << nn::to_string(path) << " path";
    }
  }
}

}  // namespace

TEST(VectorPath, BatchNormReluDropoutIsTheSameOnEveryPath) {
  for (const double p : {0.0, 0.1}) {
    on_every_path(
        [&] {
          torch::manual_seed(5);
          auto h = torch::randn({3, 64, 37}).requires_grad_(true);  // 37: a remainder after the vector lanes
          auto gamma = (torch::rand({3, 1, 37}) + 0.5).requires_grad_(true);
          auto beta = (0.1 * torch::randn({3, 1, 37})).requires_grad_(true);
          const auto r = nn::batch_norm_relu_dropout(h, gamma, beta, p, 1e-5);
          const auto g = torch::randn_like(r.output);
          r.output.backward(g);
          return std::vector<torch::Tensor>{r.output.detach(), r.batch_mean, r.batch_var, h.grad(), gamma.grad(),
                                            beta.grad()};
        },
        expect_equal);
  }
}

TEST(VectorPath, FusedTangentPassesAreTheSameOnEveryPath) {
  on_every_path(
      [] {
        torch::manual_seed(6);
        const int64_t K = 3, B = 20;
        nn::EnsembleTangentLayers L;
        const std::vector<int64_t> widths{5, 33, 33, 4};
        for (size_t i = 0; i + 1 < widths.size(); ++i) {
          L.weight.push_back(torch::randn({K, widths[i], widths[i + 1]}) * 0.3);
          L.bias.push_back(0.3 * torch::randn({K, 1, widths[i + 1]}));
          if (i + 2 < widths.size()) {
            L.scale.push_back(torch::rand({K, 1, widths[i + 1]}) + 0.5);
            L.shift.push_back(0.3 * torch::randn({K, 1, widths[i + 1]}));
          }
        }
        auto h = torch::randn({B, 5}).requires_grad_(true);
        auto dh = torch::randn({B, 5}).requires_grad_(true);
        const auto [y, dy] = nn::ensemble_tangent(L, h, dh);
        (y.square().sum() + (dy * y).sum()).backward();
        // A Linear/ReLU network's pass, with its parameters' gradients.
        std::vector<nn::TangentMlpLayer> mlp;
        for (const auto& [in, out, relu] : std::vector<std::tuple<int64_t, int64_t, bool>>{{5, 29, true}, {29, 3, false}}) {
          mlp.push_back({(0.3 * torch::randn({out, in})).requires_grad_(true), (0.1 * torch::randn({out})).requires_grad_(true),
                         relu});
        }
        auto x = torch::randn({B, 5}).requires_grad_(true);
        auto dx = torch::randn({B, 5});
        const auto [my, mdy] = nn::mlp_tangent(mlp, x, dx);
        (my.square().sum() + mdy.sum()).backward();
        return std::vector<torch::Tensor>{y.detach(),  dy.detach(),  h.grad(),          dh.grad(),
                                          my.detach(), mdy.detach(), x.grad(),          mlp[0].weight.grad(),
                                          mlp[0].bias.grad(), mlp[1].weight.grad()};
      },
      expect_equal);
}

TEST(VectorPath, TheFusedReluProductIsTheSameOnEveryPath) {
  on_every_path(
      [] {
        torch::manual_seed(7);
        auto a = torch::randn({3, 17, 23}).requires_grad_(true);
        auto b = torch::randn({3, 23, 31}).requires_grad_(true);
        auto bias = torch::randn({3, 1, 31}).requires_grad_(true);
        const auto y = nn::baddbmm_relu(bias, a, b);
        y.sum().backward();
        return std::vector<torch::Tensor>{y.detach(), a.grad(), b.grad(), bias.grad()};
      },
      expect_equal);
}

TEST(VectorPath, GradientClippingIsTheSameOnEveryPath) {
  on_every_path(
      [] {
        torch::manual_seed(8);
        std::vector<torch::Tensor> params;
        for (const int64_t n : {5000, 37, 4096 + 15}) {
          auto p = torch::zeros({n}).requires_grad_(true);
          p.mutable_grad() = torch::randn({n}) * 3.0;
          params.push_back(p);
        }
        nn::clip_grad_norm(params, 1.0);
        std::vector<torch::Tensor> grads;
        for (const auto& p : params) grads.push_back(p.grad().clone());
        return grads;
      },
      // Bit for bit on every path, the AVX-512 copy too (its reduction keeps one lane order).
      [](const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b, VectorPath path) {
        ASSERT_EQ(a.size(), b.size());
        for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(torch::equal(a[i], b[i])) << nn::to_string(path);
      });
}

TEST(VectorPath, AdamAgreesWithinRoundingOnEveryPath) {
  on_every_path(
      [] {
        torch::manual_seed(9);
        auto p = torch::randn({1003});
        nn::AdamOptions o;
        o.lr = 1e-2;
        o.weight_decay = 1e-4;
        nn::Adam adam({p}, o);
        for (int s = 0; s < 5; ++s) {
          p.mutable_grad() = torch::randn({1003});
          adam.step();
        }
        return std::vector<torch::Tensor>{p.clone()};
      },
      [](const std::vector<torch::Tensor>& reference, const std::vector<torch::Tensor>& got, VectorPath path) {
        EXPECT_TRUE(torch::allclose(got[0], reference[0], 1e-6, 1e-7)) << nn::to_string(path);
      });
}

TEST(VectorPath, NamesAndUnsupportedPathsAreErrors) {
  EXPECT_EQ(nn::parse_vector_path("avx2", "x"), VectorPath::avx2);
  EXPECT_EQ(nn::parse_vector_path("avx512", "x"), VectorPath::avx512);
  EXPECT_EQ(nn::parse_vector_path("baseline", "x"), VectorPath::baseline);
  EXPECT_THAT(test::error_of([] { nn::parse_vector_path("sse9", "CDM_VECTOR_PATH"); }),
              HasSubstr("CDM_VECTOR_PATH: unknown vector path 'sse9'"));
  EXPECT_TRUE(nn::vector_path_supported(VectorPath::baseline));
  EXPECT_TRUE(nn::vector_path_supported(nn::best_vector_path()));
  if (!nn::vector_path_supported(VectorPath::avx512)) {
    PathGuard guard;
    EXPECT_THAT(test::error_of([] { nn::set_vector_path(VectorPath::avx512); }), HasSubstr("does not run it"));
  }
  // The environment variable is checked as the programs check it.
  ::setenv("CDM_VECTOR_PATH", "sse9", 1);
  EXPECT_THAT(test::error_of([] { nn::check_vector_environment(); }), HasSubstr("unknown vector path"));
  ::setenv("CDM_VECTOR_PATH", "baseline", 1);
  EXPECT_NO_THROW(nn::check_vector_environment());
  ::unsetenv("CDM_VECTOR_PATH");
  EXPECT_FALSE(nn::cpu_model().empty());
  EXPECT_FALSE(nn::cpu_vector_extensions().empty());
}
