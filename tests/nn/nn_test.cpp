#include <cmath>

#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/nn/ensemble_linear.h"
#include "cdm/nn/mlp.h"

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
