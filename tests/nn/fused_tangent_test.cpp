#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/nn/fused_tangent.h"
#include "cdm/nn/mlp.h"

using namespace cdm;

namespace {

// Random layers of K members: widths in → hidden… → out, batch-norm-like affine maps.
nn::EnsembleTangentLayers random_layers(int64_t K, const std::vector<int64_t>& widths) {
  nn::EnsembleTangentLayers L;
  for (size_t i = 0; i + 1 < widths.size(); ++i) {
    L.weight.push_back(torch::randn({K, widths[i], widths[i + 1]}) / std::sqrt(static_cast<double>(widths[i])));
    L.bias.push_back(0.3 * torch::randn({K, 1, widths[i + 1]}));
    if (i + 2 < widths.size()) {
      L.scale.push_back(torch::rand({K, 1, widths[i + 1]}) + 0.5);
      L.shift.push_back(0.3 * torch::randn({K, 1, widths[i + 1]}));
    }
  }
  return L;
}

// The same maps as tensor operations, in double.
std::pair<torch::Tensor, torch::Tensor> reference(const nn::EnsembleTangentLayers& L, torch::Tensor h,
                                                  torch::Tensor dh) {
  const int64_t K = L.weight[0].size(0);
  if (h.dim() == 2) h = h.unsqueeze(0).expand({K, -1, -1});
  if (dh.dim() == 2) dh = dh.unsqueeze(0).expand({K, -1, -1});
  for (size_t i = 0; i < L.scale.size(); ++i) {
    const auto w = L.weight[i].to(torch::kDouble), sc = L.scale[i].to(torch::kDouble);
    const auto s = (torch::bmm(h, w) + L.bias[i].to(torch::kDouble)) * sc + L.shift[i].to(torch::kDouble);
    h = torch::relu(s);
    dh = torch::bmm(dh, w) * sc * s.gt(0).to(torch::kDouble);
  }
  const auto w = L.weight.back().to(torch::kDouble);
  return {torch::bmm(h, w) + L.bias.back().to(torch::kDouble), torch::bmm(dh, w)};
}

void expect_close(const torch::Tensor& got, const torch::Tensor& want, const char* what) {
  ASSERT_EQ(got.sizes(), want.sizes()) << what;
  const double err = (got.to(torch::kDouble) - want).abs().max().item<double>();
  const double scale = want.abs().max().item<double>();
  EXPECT_LT(err, 1e-5 * (1.0 + scale)) << what << ": " << err << " at scale " << scale;
}

}  // namespace

TEST(EnsembleTangent, EqualsTheTensorOperationsInValuesAndInputGradients) {
  seed_torch(0);
  const int64_t K = 3, B = 9;
  const auto L = random_layers(K, {5, 16, 12, 4});
  for (const bool shared : {true, false}) {
    const std::vector<int64_t> shape = shared ? std::vector<int64_t>{B, 5} : std::vector<int64_t>{K, B, 5};
    const auto h0 = torch::randn(shape), dh0 = torch::randn(shape);
    ASSERT_TRUE(nn::ensemble_tangent_supported(L, h0, dh0));
    const auto h = h0.clone().requires_grad_(true), dh = dh0.clone().requires_grad_(true);
    const auto [y, dy] = nn::ensemble_tangent(L, h, dh);
    const auto hd = h0.to(torch::kDouble).requires_grad_(true), dhd = dh0.to(torch::kDouble).requires_grad_(true);
    const auto [ry, rdy] = reference(L, hd, dhd);
    expect_close(y, ry, "y");
    expect_close(dy, rdy, "dy");
    const auto gy = torch::randn(ry.sizes()), gdy = torch::randn(ry.sizes());
    ((y * gy).sum() + (dy * gdy).sum()).backward();
    ((ry * gy.to(torch::kDouble)).sum() + (rdy * gdy.to(torch::kDouble)).sum()).backward();
    expect_close(h.grad(), hd.grad(), "dL/dh");
    expect_close(dh.grad(), dhd.grad(), "dL/d(dh)");
    // Without recorded gradients the same values, through the pass that keeps nothing.
    torch::NoGradGuard no_grad;
    const auto [y2, dy2] = nn::ensemble_tangent(L, h0, dh0);
    EXPECT_TRUE(torch::equal(y2, y.detach())) << shared;
    EXPECT_TRUE(torch::equal(dy2, dy.detach())) << shared;
  }
}

TEST(EnsembleTangent, OneOutputsGradientAloneAndNanThroughTheRelu) {
  seed_torch(1);
  const auto L = random_layers(2, {3, 8, 2});
  const auto h = torch::randn({4, 3}).requires_grad_(true), dh = torch::randn({4, 3}).requires_grad_(true);
  const auto out = nn::ensemble_tangent(L, h, dh);
  // A second-order backward pass is refused rather than silently missing the node.
  EXPECT_THROW(torch::autograd::grad({out.second.sum()}, {dh}, {}, /*retain_graph=*/true, /*create_graph=*/true),
               std::exception);
  out.second.sum().backward();  // only the tangent's gradient: the primal's is zero
  EXPECT_EQ(h.grad().abs().sum().item<double>(), 0.0);
  EXPECT_GT(dh.grad().abs().sum().item<double>(), 0.0);
  torch::NoGradGuard no_grad;
  auto bad = torch::randn({4, 3});
  bad[1][0] = std::numeric_limits<float>::quiet_NaN();
  const auto [y, dy] = nn::ensemble_tangent(L, bad, torch::randn({4, 3}));
  EXPECT_TRUE(y.select(1, 1).isnan().all().item<bool>());  // every member's row 1
  EXPECT_FALSE(y.select(1, 0).isnan().any().item<bool>());
}

TEST(EnsembleTangent, TakesOnlyConstantFloatCpuLayersThatFit) {
  seed_torch(2);
  auto L = random_layers(2, {3, 8, 2});
  const auto h = torch::randn({4, 3});
  EXPECT_TRUE(nn::ensemble_tangent_supported(L, h, h));
  EXPECT_FALSE(nn::ensemble_tangent_supported(L, h.to(torch::kDouble), h.to(torch::kDouble)));
  EXPECT_FALSE(nn::ensemble_tangent_supported(L, h, torch::randn({5, 3})));
  EXPECT_FALSE(nn::ensemble_tangent_supported(L, torch::randn({3, 4, 3}), torch::randn({3, 4, 3})));  // K = 2
  EXPECT_FALSE(nn::ensemble_tangent_supported(L, torch::randn({4, 5}), torch::randn({4, 5})));
  L.weight[0].requires_grad_(true);
  EXPECT_FALSE(nn::ensemble_tangent_supported(L, h, h));  // its gradient would be lost
  {
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(nn::ensemble_tangent_supported(L, h, h));
  }
  EXPECT_THROW(nn::ensemble_tangent(L, h, h), cdm::Error);
}

TEST(MlpTangent, EqualsTheTensorOperationsInValuesAndEveryGradient) {
  seed_torch(3);
  auto mlp = nn::make_mlp({5, {16, 8}, 3});
  auto ref = nn::make_mlp({5, {16, 8}, 3});
  {
    torch::NoGradGuard no_grad;
    for (size_t i = 0; i < mlp->parameters().size(); ++i) ref->parameters()[i].copy_(mlp->parameters()[i]);
  }
  ref->to(torch::kDouble);  // double: the tensor operations
  const auto x0 = torch::randn({11, 5}), dx0 = torch::randn({11, 5});
  const auto x = x0.clone().requires_grad_(true), dx = dx0.clone().requires_grad_(true);
  const auto xd = x0.to(torch::kDouble).requires_grad_(true), dxd = dx0.to(torch::kDouble).requires_grad_(true);
  const auto [y, dy] = nn::mlp_forward_tangent(mlp, x, dx);
  const auto [ry, rdy] = nn::mlp_forward_tangent(ref, xd, dxd);
  expect_close(y, ry, "y");
  expect_close(dy, rdy, "dy");
  const auto gy = torch::randn({11, 3}), gdy = torch::randn({11, 3});
  ((y * gy).sum() + (dy * gdy).sum()).backward();
  ((ry * gy.to(torch::kDouble)).sum() + (rdy * gdy.to(torch::kDouble)).sum()).backward();
  expect_close(x.grad(), xd.grad(), "dL/dx");
  expect_close(dx.grad(), dxd.grad(), "dL/d(dx)");
  for (size_t i = 0; i < mlp->parameters().size(); ++i) {
    expect_close(mlp->parameters()[i].grad(), ref->parameters()[i].grad(), "dL/dparameter");
  }
}

TEST(MlpTangent, ParametersAloneAndWithoutRecording) {
  seed_torch(4);
  auto mlp = nn::make_mlp({3, {8}, 2});
  const auto x = torch::randn({6, 3}), dx = torch::randn({6, 3});
  const auto [y, dy] = nn::mlp_forward_tangent(mlp, x, dx);  // inputs need no gradient
  dy.square().sum().backward();
  for (const auto& p : mlp->parameters()) EXPECT_TRUE(p.grad().defined());
  EXPECT_GT(mlp->parameters()[0].grad().abs().sum().item<double>(), 0.0);
  torch::NoGradGuard no_grad;
  const auto [y2, dy2] = nn::mlp_forward_tangent(mlp, x, dx);
  EXPECT_TRUE(torch::equal(y2, y.detach()));
  EXPECT_TRUE(torch::equal(dy2, dy.detach()));
  EXPECT_FALSE(y2.requires_grad());
}

TEST(MlpTangent, TakesOnlyFloatCpuLayersThatChain) {
  seed_torch(5);
  std::vector<nn::TangentMlpLayer> layers{{torch::randn({8, 3}), torch::randn({8}), true},
                                          {torch::randn({2, 8}), torch::randn({2}), false}};
  const auto x = torch::randn({4, 3});
  EXPECT_TRUE(nn::mlp_tangent_supported(layers, x, x));
  EXPECT_FALSE(nn::mlp_tangent_supported(layers, x.to(torch::kDouble), x.to(torch::kDouble)));
  EXPECT_FALSE(nn::mlp_tangent_supported(layers, torch::randn({4, 5}), torch::randn({4, 5})));
  layers[1].weight = torch::randn({2, 7});
  EXPECT_FALSE(nn::mlp_tangent_supported(layers, x, x));
  EXPECT_THROW(nn::mlp_tangent(layers, x, x), cdm::Error);
}
