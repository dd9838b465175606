#include <limits>

#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/nn/extreme_eigenvalues.h"

using namespace cdm;

namespace {

// Symmetric positive definite matrices [.., n, n].
torch::Tensor spd(std::vector<int64_t> batch, int64_t n, torch::Dtype dtype) {
  batch.push_back(n);
  batch.push_back(n);
  const auto a = torch::randn(batch, dtype);
  return torch::matmul(a, a.transpose(-1, -2)) + 0.1 * torch::eye(n, dtype);
}

}  // namespace

TEST(ExtremeEigenvalues, EqualEigvalshInValuesAndGradients) {
  seed_torch(0);
  for (const int64_t n : {1, 3, 17}) {
    const auto M0 = spd({2, 5}, n, torch::kDouble);
    const auto M = M0.clone().requires_grad_(true), R = M0.clone().requires_grad_(true);
    const auto got = nn::extreme_eigenvalues(M);
    const auto all = torch::linalg_eigvalsh(R);
    const auto want = torch::stack({all.select(-1, 0), all.select(-1, n - 1)}, -1);
    ASSERT_EQ(got.sizes(), (std::vector<int64_t>{2, 5, 2}));
    EXPECT_LT((got - want).abs().max().item<double>(), 1e-10 * want.abs().max().item<double>()) << n;
    const auto g = torch::randn({2, 5, 2}, torch::kDouble);
    (got * g).sum().backward();
    (want * g).sum().backward();
    EXPECT_LT((M.grad() - R.grad()).abs().max().item<double>(), 1e-8) << n;
    // float32: its own precision, as eigvalsh in float32.
    const auto f = nn::extreme_eigenvalues(M0.to(torch::kFloat));
    EXPECT_EQ(f.scalar_type(), torch::kFloat);
    EXPECT_LT((f.to(torch::kDouble) - want).abs().max().item<double>(), 1e-4 * want.abs().max().item<double>()) << n;
  }
}

TEST(ExtremeEigenvalues, ReadsTheLowerTriangleAndRejectsNonSquareInput) {
  seed_torch(1);
  const auto M = spd({4}, 3, torch::kDouble);
  const auto upper_garbage = M.tril() + torch::randn({4, 3, 3}, torch::kDouble).triu(1);
  EXPECT_TRUE(torch::allclose(nn::extreme_eigenvalues(upper_garbage), nn::extreme_eigenvalues(M), 0, 1e-12));
  EXPECT_THROW(nn::extreme_eigenvalues(torch::randn({3, 4})), cdm::Error);
  // A matrix that is not finite gives NaN, the others their values.
  auto bad = M.clone();
  bad[1][0][0] = std::numeric_limits<double>::quiet_NaN();
  const auto eig = nn::extreme_eigenvalues(bad);
  EXPECT_TRUE(eig[1].isnan().all().item<bool>());
  EXPECT_TRUE(torch::allclose(eig[0], nn::extreme_eigenvalues(M)[0]));
  EXPECT_THROW(nn::extreme_eigenvalues(torch::randn({3})), cdm::Error);
}
