#include <cmath>

#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/nn/batch_norm_relu_dropout.h"
#include "cdm/nn/ensemble_linear.h"
#include "cdm/nn/mlp.h"
#include "tests/support/gradcheck.h"

using namespace cdm;

TEST(EnsembleLinear, EqualsOneMatmulPerMember) {
  seed_torch(0);
  nn::EnsembleLinear layer(4, 3, 5);
  const auto x = torch::randn({4, 7, 3});
  const auto y = layer->forward(x);
  ASSERT_EQ(y.sizes(), (std::vector<int64_t>{4, 7, 5}));
  for (int64_t k = 0; k < 4; ++k) {
    const auto want = torch::matmul(x[k], layer->weight[k]) + layer->bias[k];
    EXPECT_TRUE(torch::allclose(y[k], want, 1e-6, 1e-6)) << k;
  }
}

TEST(EnsembleLinear, ForwardReluIsTheReluOfForward) {
  seed_torch(0);
  nn::EnsembleLinear layer(2, 3, 5);
  const auto x = torch::randn({2, 7, 3});
  EXPECT_TRUE(torch::allclose(layer->forward_relu(x), torch::relu(layer->forward(x)), 1e-6, 1e-6));
}

TEST(EnsembleLinear, XavierBoundAndIndependentMembers) {
  seed_torch(1);
  nn::EnsembleLinear layer(3, 64, 32);
  const double bound = std::sqrt(6.0 / (64 + 32));
  EXPECT_LE(layer->weight.abs().max().item<double>(), bound);
  EXPECT_GT(layer->weight.abs().max().item<double>(), 0.9 * bound);
  EXPECT_FALSE(torch::equal(layer->weight[0], layer->weight[1]));
  EXPECT_EQ(layer->bias.abs().sum().item<double>(), 0.0);
}

TEST(Mlp, ShapesAndInitialisation) {
  seed_torch(2);
  auto mlp = nn::make_mlp({5, {16, 8}, 2});
  EXPECT_EQ(mlp->forward(torch::randn({10, 5})).sizes(), (std::vector<int64_t>{10, 2}));
  EXPECT_EQ(nn::parameter_count(*mlp), 5 * 16 + 16 + 16 * 8 + 8 + 8 * 2 + 2);
  EXPECT_THROW(nn::make_mlp({0, {4}, 1}), cdm::Error);
}

TEST(Mlp, ForwardTangentIsTheJacobianVectorProduct) {
  seed_torch(3);
  auto mlp = nn::make_mlp({5, {16, 8}, 3});
  mlp->to(torch::kDouble);
  const auto x = torch::randn({20, 5}, torch::kDouble), dx = torch::randn({20, 5}, torch::kDouble);
  const auto [y, dy] = nn::mlp_forward_tangent(mlp, x, dx);
  EXPECT_TRUE(torch::allclose(y, mlp->forward(x), 0, 1e-14));
  const auto ref = test::reference_jvp([&](const torch::Tensor& a) { return mlp->forward(a); }, x, dx);
  EXPECT_LT((dy - ref).abs().max().item<double>(), 1e-12);
  // Differentiable: a loss of the tangent reaches the weights.
  dy.square().sum().backward();
  EXPECT_GT(mlp->parameters()[0].grad().abs().sum().item<double>(), 0.0);

  torch::nn::Sequential with_tanh(torch::nn::Linear(2, 2), torch::nn::Tanh());
  EXPECT_THROW(nn::mlp_forward_tangent(with_tanh, torch::randn({1, 2}), torch::randn({1, 2})), cdm::Error);
}

TEST(Mlp, FusedForwardEqualsTheSequentialInValuesAndGradients) {
  seed_torch(4);
  for (const auto activation : {nn::Activation::relu, nn::Activation::tanh}) {
    auto mlp = nn::make_mlp({5, {16, 8}, 3, activation});
    const auto x = torch::randn({20, 5}, torch::requires_grad());
    const auto fused = nn::mlp_forward(mlp, x), plain = mlp->forward(x);
    EXPECT_TRUE(torch::allclose(fused, plain, 1e-5, 1e-6));
    const auto w = torch::randn_like(plain);
    const auto params = mlp->parameters();
    std::vector<torch::Tensor> inputs{x};
    inputs.insert(inputs.end(), params.begin(), params.end());
    const auto g_fused = torch::autograd::grad({(fused * w).sum()}, inputs);
    const auto g_plain = torch::autograd::grad({(plain * w).sum()}, inputs);
    for (size_t i = 0; i < inputs.size(); ++i) EXPECT_TRUE(torch::allclose(g_fused[i], g_plain[i], 1e-5, 1e-6)) << i;
  }
  // A ReLU that follows no Linear layer runs as it is.
  torch::nn::Sequential relu_first(torch::nn::ReLU(), torch::nn::Linear(4, 2), torch::nn::ReLU());
  const auto x = torch::randn({3, 4});
  EXPECT_TRUE(torch::allclose(nn::mlp_forward(relu_first, x), relu_first->forward(x), 1e-6, 1e-6));
  // A Linear layer without a bias runs as it is.
  torch::nn::Sequential no_bias(torch::nn::Linear(torch::nn::LinearOptions(4, 3).bias(false)), torch::nn::ReLU());
  EXPECT_TRUE(torch::allclose(nn::mlp_forward(no_bias, x), no_bias->forward(x), 1e-6, 1e-6));
}

TEST(Mlp, WorkspaceForwardEqualsTheModuleAndReusesItsBuffers) {
  seed_torch(5);
  auto mlp = nn::make_mlp({4, {8, 8}, 2});
  nn::MlpWorkspace ws;
  const auto x = torch::randn({3, 4});
  EXPECT_THROW(ws.forward(mlp, x), cdm::Error);  // grad mode on
  torch::NoGradGuard no_grad;
  const auto first = ws.forward(mlp, x);
  EXPECT_TRUE(torch::allclose(first, mlp->forward(x), 1e-6, 1e-6));
  const auto* data = first.data_ptr<float>();
  const auto x2 = torch::randn({3, 4});
  const auto& second = ws.forward(mlp, x2);
  EXPECT_EQ(second.data_ptr<float>(), data);
  EXPECT_TRUE(torch::allclose(second, mlp->forward(x2), 1e-6, 1e-6));
  EXPECT_EQ(ws.forward(mlp, torch::randn({5, 4})).size(0), 5);  // a new shape gets new buffers
  torch::nn::Sequential relu_first(torch::nn::ReLU(), torch::nn::Linear(4, 2));
  EXPECT_THROW(ws.forward(relu_first, x), cdm::Error);
}

TEST(Mlp, FrozenParametersSendNoGradientAndRestoreTheFlags) {
  auto mlp = nn::make_mlp({3, {4}, 1});
  mlp->parameters()[1].set_requires_grad(false);
  const auto x = torch::randn({6, 3});
  torch::Tensor out;
  {
    nn::FrozenParameters frozen(*mlp);
    for (const auto& p : mlp->parameters()) EXPECT_FALSE(p.requires_grad());
    out = mlp->forward(x).sum();
  }
  EXPECT_FALSE(out.requires_grad());
  const auto params = mlp->parameters();
  for (size_t i = 0; i < params.size(); ++i) EXPECT_EQ(params[i].requires_grad(), i != 1) << i;
}

TEST(Mlp, PolyakMovesTargetByTau) {
  seed_torch(3);
  auto a = nn::make_mlp({3, {4}, 1}), b = nn::make_mlp({3, {4}, 1});
  std::vector<torch::Tensor> before;
  for (const auto& p : b->parameters()) before.push_back(p.clone());
  nn::polyak_update(*a, *b, 0.25);
  const auto pa = a->parameters(), pb = b->parameters();
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_TRUE(torch::allclose(pb[i], 0.75 * before[i] + 0.25 * pa[i], 1e-6, 1e-7));
  }
  nn::copy_parameters(*a, *b);
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pb[i]));
}

namespace {

// The separate operations the fused node replaces.
torch::Tensor plain_bn_relu(const torch::Tensor& h, const torch::Tensor& gamma, const torch::Tensor& beta,
                            double eps) {
  const auto vm = torch::var_mean(h, {1}, /*unbiased=*/false, /*keepdim=*/true);
  return torch::relu((h - std::get<1>(vm)) * torch::rsqrt(std::get<0>(vm) + eps) * gamma + beta);
}

struct BnInputs {
  torch::Tensor h, gamma, beta;
  explicit BnInputs(int64_t K = 3, int64_t B = 37, int64_t W = 20) {
    h = (torch::randn({K, B, W}) * 2 + 0.5).requires_grad_();
    gamma = (torch::rand({K, 1, W}) + 0.5).requires_grad_();
    beta = (torch::randn({K, 1, W}) * 0.3).requires_grad_();
  }
};

}  // namespace

TEST(BatchNormReluDropout, WithoutDropoutEqualsTheSeparateOperations) {
  seed_torch(3);
  BnInputs a;
  const auto fused = nn::batch_norm_relu_dropout(a.h, a.gamma, a.beta, 0.0, 1e-5);
  const auto want = plain_bn_relu(a.h, a.gamma, a.beta, 1e-5);
  EXPECT_TRUE(torch::allclose(fused.output, want, 1e-5, 1e-5));
  const auto vm = torch::var_mean(a.h.detach(), {1}, false, true);
  EXPECT_TRUE(torch::allclose(fused.batch_mean, std::get<1>(vm), 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(fused.batch_var, std::get<0>(vm), 1e-4, 1e-5));

  const auto gy = torch::randn_like(want);
  const auto g_fused = torch::autograd::grad({fused.output}, {a.h, a.gamma, a.beta}, {gy});
  const auto g_want = torch::autograd::grad({want}, {a.h, a.gamma, a.beta}, {gy});
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(torch::allclose(g_fused[i], g_want[i], 1e-4, 1e-5))
        << i << ": max diff " << (g_fused[i] - g_want[i]).abs().max().item<double>();
  }
}

TEST(BatchNormReluDropout, DropsAtRateAndScalesTheRestAndTheirGradients) {
  seed_torch(4);
  BnInputs a(2, 256, 256);
  const double p = 0.3;
  const auto fused = nn::batch_norm_relu_dropout(a.h, a.gamma, a.beta, p, 1e-5);
  const auto plain = plain_bn_relu(a.h, a.gamma, a.beta, 1e-5).detach();
  const auto active = plain > 0;
  const auto kept = fused.output.detach() > 0;
  const double drop_rate = 1.0 - kept.logical_and(active).sum().item<double>() / active.sum().item<double>();
  EXPECT_NEAR(drop_rate, p, 0.01);
  // Kept elements are the ReLU output scaled by 1/(1 − p).
  EXPECT_TRUE(torch::allclose(fused.output.detach().masked_select(kept), plain.masked_select(kept) / (1 - p), 1e-4,
                              1e-5));
  // Gradient of beta: the upstream gradient of the kept elements, scaled.
  const auto gy = torch::randn_like(plain);
  const auto g = torch::autograd::grad({fused.output}, {a.beta}, {gy})[0];
  const auto want = (gy * kept.to(torch::kFloat)).sum(1, true) / (1 - p);
  EXPECT_TRUE(torch::allclose(g, want, 1e-3, 1e-4));
}

TEST(BatchNormReluDropout, MasksOfMembersRowsAndNeighboursAreIndependent) {
  seed_torch(6);
  // beta = 10 keeps every pre-dropout activation positive: the output is zero exactly where dropped.
  const auto h = torch::randn({4, 512, 128});
  const auto gamma = torch::ones({4, 1, 128}), beta = torch::full({4, 1, 128}, 10.0);
  const double p = 0.25;
  const auto dropped = (nn::batch_norm_relu_dropout(h, gamma, beta, p, 1e-5).output == 0).to(torch::kDouble);
  // Each member, each column and each row-half drops at the rate (σ of one member's rate ≈ 0.0019).
  const auto member_rate = dropped.mean({1, 2});
  EXPECT_LT((member_rate - p).abs().max().item<double>(), 0.01);
  const auto column_rate = dropped.mean({1});
  EXPECT_LT((column_rate - p).abs().max().item<double>(), 0.12);
  // Neighbours along a row, along a column and across members: no correlation.
  auto corr = [](const torch::Tensor& a, const torch::Tensor& b) {
    const auto da = a - a.mean(), db = b - b.mean();
    return ((da * db).mean() / (da.std(false) * db.std(false))).item<double>();
  };
  using torch::indexing::Slice;
  EXPECT_LT(std::abs(corr(dropped.index({Slice(), Slice(), Slice(1)}), dropped.index({Slice(), Slice(), Slice(0, -1)}))),
            0.01);
  EXPECT_LT(std::abs(corr(dropped.index({Slice(), Slice(1)}), dropped.index({Slice(), Slice(0, -1)}))), 0.01);
  EXPECT_LT(std::abs(corr(dropped[0], dropped[1])), 0.01);
}

TEST(BatchNormReluDropout, SameSeedSameMaskAndBadInputIsAnError) {
  BnInputs a(2, 16, 8);
  seed_torch(5);
  const auto y1 = nn::batch_norm_relu_dropout(a.h, a.gamma, a.beta, 0.5, 1e-5).output;
  seed_torch(5);
  const auto y2 = nn::batch_norm_relu_dropout(a.h, a.gamma, a.beta, 0.5, 1e-5).output;
  const auto y3 = nn::batch_norm_relu_dropout(a.h, a.gamma, a.beta, 0.5, 1e-5).output;
  EXPECT_TRUE(torch::equal(y1, y2));
  EXPECT_FALSE(torch::equal(y2, y3));
  EXPECT_THROW(nn::batch_norm_relu_dropout(a.h, a.gamma, a.beta, 1.0, 1e-5), Error);
  EXPECT_THROW(nn::batch_norm_relu_dropout(a.h.to(torch::kDouble), a.gamma, a.beta, 0.1, 1e-5), Error);
  EXPECT_THROW(nn::batch_norm_relu_dropout(a.h, a.gamma.squeeze(1), a.beta, 0.1, 1e-5), Error);
}
