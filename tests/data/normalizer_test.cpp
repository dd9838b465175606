#include "cdm/data/normalizer.h"

#include <sstream>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cdm/core/error.h"

namespace cdm::data {
namespace {

// Rows with per-feature means (−3, 0, 100, 1e-3) and stds (0.5, 2, 30, 1e-2), in float64.
torch::Tensor sample_rows(int64_t n, uint64_t seed) {
  torch::manual_seed(seed);
  const auto mean = torch::tensor({-3.0, 0.0, 100.0, 1e-3}, torch::kDouble);
  const auto sd = torch::tensor({0.5, 2.0, 30.0, 1e-2}, torch::kDouble);
  return torch::randn({n, 4}, torch::kDouble) * sd + mean;
}

TEST(Normalizer, IdentityBeforeData) {
  RunningNormalizer norm(3);
  const auto x = torch::randn({5, 3});
  EXPECT_TRUE(torch::equal(norm.normalize(x), x));
  EXPECT_EQ(norm.count(), 0.0);
}

TEST(Normalizer, ChunkedUpdatesMatchTheWholeData) {
  const auto x = sample_rows(1000, 1);
  RunningNormalizer chunked(4), whole(4);
  // Uneven chunks, a single row and an empty chunk exercise every branch of Chan's merge.
  const int64_t cuts[] = {0, 1, 8, 8, 300, 701, 1000};
  for (size_t i = 0; i + 1 < std::size(cuts); ++i) chunked.update(x.slice(0, cuts[i], cuts[i + 1]));
  whole.fit(x);
  const auto ref_mean = x.mean(0);
  const auto ref_var = (x - ref_mean).square().mean(0);  // population variance
  EXPECT_EQ(chunked.count(), 1000.0);
  // float64 accumulation: agreement to 1e-12 relative to each feature's scale.
  EXPECT_TRUE(torch::allclose(chunked.mean_f64(), ref_mean, 1e-12, 1e-14));
  EXPECT_TRUE(torch::allclose(chunked.var_f64(), ref_var, 1e-10, 1e-16));
  EXPECT_TRUE(torch::allclose(whole.mean_f64(), ref_mean, 1e-12, 1e-14));
  EXPECT_TRUE(torch::allclose(whole.var_f64(), ref_var, 1e-10, 1e-16));
}

TEST(Normalizer, FitReplacesTheStatistics) {
  RunningNormalizer norm(4);
  norm.update(sample_rows(100, 2) + 50.0);
  const auto x = sample_rows(200, 3);
  norm.fit(x);
  EXPECT_EQ(norm.count(), 200.0);
  EXPECT_TRUE(torch::allclose(norm.mean_f64(), x.mean(0), 1e-12, 1e-14));
}

TEST(Normalizer, NormalisedDataHasZeroMeanUnitStdAndRoundTrips) {
  const auto x = sample_rows(2000, 4).to(torch::kFloat);
  RunningNormalizer norm(4);
  norm.update(x);
  const auto z = norm.normalize(x);
  EXPECT_LT(z.mean(0).abs().max().item<double>(), 1e-4);
  EXPECT_LT((z.square().mean(0).sqrt() - 1.0).abs().max().item<double>(), 1e-4);
  // float32 round trip: relative error of a few ulps of the feature scale.
  EXPECT_TRUE(torch::allclose(norm.denormalize(z), x, 1e-5, 1e-5));
  EXPECT_TRUE(torch::allclose(norm.denormalize_scale(z), (x - norm.mean()), 1e-5, 1e-5));
  // Broadcasts over leading dimensions.
  EXPECT_EQ(norm.normalize(x.view({2, 1000, 4})).sizes(), (std::vector<int64_t>{2, 1000, 4}));
}

TEST(Normalizer, StdIsFlooredForConstantFeatures) {
  RunningNormalizer norm(2, 1e-3);
  auto x = torch::zeros({10, 2});
  x.select(1, 0).fill_(7.0);
  x.select(1, 1).copy_(torch::arange(10));
  norm.update(x);
  EXPECT_FLOAT_EQ(norm.std()[0].item<float>(), 1e-3f);
  EXPECT_GT(norm.std()[1].item<float>(), 1.0f);
  const auto z = norm.normalize(torch::tensor({{7.001f, 0.0f}}));
  EXPECT_NEAR(z[0][0].item<double>(), 1.0, 1e-2);
  EXPECT_TRUE(torch::isfinite(z).all().item<bool>());
}

TEST(Normalizer, BadInputThrows) {
  RunningNormalizer norm(3);
  EXPECT_THROW(norm.update(torch::zeros({4, 2})), Error);
  EXPECT_THROW(norm.update(torch::zeros({3})), Error);
  EXPECT_THROW(norm.fit(torch::zeros({0, 3})), Error);
  EXPECT_THROW(norm.normalize(torch::zeros({4, 2})), Error);
  auto bad = torch::zeros({2, 3});
  bad[1][2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(norm.update(bad), Error);
  EXPECT_EQ(norm.count(), 0.0);
  EXPECT_THROW(RunningNormalizer(0), Error);
  EXPECT_THROW(RunningNormalizer(2, 0.0), Error);
}

TEST(Normalizer, SaveLoadRoundTripAndDimMismatch) {
  RunningNormalizer norm(4, 1e-4);
  norm.update(sample_rows(300, 5));
  torch::serialize::OutputArchive out;
  norm.save(out);
  std::stringstream stream;
  out.save_to(stream);

  torch::serialize::InputArchive in;
  in.load_from(stream);
  RunningNormalizer loaded(4);
  loaded.load(in);
  EXPECT_EQ(loaded.count(), norm.count());
  EXPECT_EQ(loaded.min_std(), 1e-4);
  EXPECT_TRUE(torch::equal(loaded.mean_f64(), norm.mean_f64()));
  EXPECT_TRUE(torch::equal(loaded.var_f64(), norm.var_f64()));
  EXPECT_TRUE(torch::equal(loaded.std(), norm.std()));
  // Continues merging as the original does.
  const auto more = sample_rows(50, 6);
  norm.update(more);
  loaded.update(more);
  EXPECT_TRUE(torch::equal(loaded.mean_f64(), norm.mean_f64()));

  RunningNormalizer other(3);
  EXPECT_THROW(other.load(in), Error);
  EXPECT_EQ(other.count(), 0.0);
  torch::serialize::InputArchive empty;
  EXPECT_THROW(other.load(empty), Error);
}

}  // namespace
}  // namespace cdm::data
