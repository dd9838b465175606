// nn::Adam against torch::optim::Adam, and the shared gradient clip against LibTorch's.

#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/nn/adam.h"
#include "cdm/nn/gradients.h"

using namespace cdm;

namespace {

// The same parameters (float32: the fused path; a non-contiguous float64 view: the tensor path) and
// the same gradients for both optimisers, 100 steps; the largest relative difference.
double max_difference_after_100_steps(double weight_decay, bool fused_path) {
  torch::manual_seed(3);
  const auto options = torch::TensorOptions().dtype(fused_path ? torch::kFloat : torch::kDouble);
  std::vector<torch::Tensor> ours, theirs;
  for (const auto& shape : std::vector<std::vector<int64_t>>{{37}, {5, 19}, {3, 4, 11}}) {
    auto p = torch::randn(shape, options);
    if (!fused_path && p.dim() >= 2) p = p.transpose(0, 1);  // not contiguous
    ours.push_back(p.clone().set_requires_grad(true));
    theirs.push_back(p.clone().set_requires_grad(true));
  }
  nn::AdamOptions o;
  o.lr = 1e-2;
  o.weight_decay = weight_decay;
  nn::Adam adam(ours, o);
  torch::optim::Adam reference(theirs, torch::optim::AdamOptions(o.lr).weight_decay(weight_decay));
  double worst = 0.0;
  for (int step = 0; step < 100; ++step) {
    for (size_t i = 0; i < ours.size(); ++i) {
      const auto g = torch::randn(ours[i].sizes(), options) * (1.0 + step % 7);
      ours[i].mutable_grad() = g.clone();
      theirs[i].mutable_grad() = g.clone();
    }
    adam.step();
    reference.step();
  }
  for (size_t i = 0; i < ours.size(); ++i) {
    const auto diff = (ours[i] - theirs[i]).abs().max().item<double>();
    const auto scale = theirs[i].abs().max().item<double>();
    worst = std::max(worst, diff / scale);
  }
  EXPECT_EQ(adam.steps(), 100);
  return worst;
}

}  // namespace

TEST(Adam, MatchesTorchOptimAdamOnTheFusedPath) {
  EXPECT_LT(max_difference_after_100_steps(0.0, true), 1e-5);
  EXPECT_LT(max_difference_after_100_steps(0.01, true), 1e-5);
}

TEST(Adam, MatchesTorchOptimAdamOnTheTensorPath) {
  EXPECT_LT(max_difference_after_100_steps(0.0, false), 1e-12);
  EXPECT_LT(max_difference_after_100_steps(0.01, false), 1e-12);
}

TEST(Adam, SkipsParametersWithoutAGradientAndRoundTripsItsState) {
  auto a = torch::ones({4}).set_requires_grad(true);
  auto b = torch::ones({2}).set_requires_grad(true);
  nn::Adam adam({a, b}, nn::AdamOptions{});
  a.mutable_grad() = torch::ones({4});
  adam.step();
  EXPECT_LT(a[0].item<float>(), 1.0f);
  EXPECT_EQ(b[0].item<float>(), 1.0f);
  torch::serialize::OutputArchive out;
  adam.save(out);
  std::stringstream ss;
  out.save_to(ss);
  torch::serialize::InputArchive in;
  in.load_from(ss);
  nn::Adam other({a.detach().clone(), b.detach().clone()}, nn::AdamOptions{});
  other.load(in, "test");
  EXPECT_EQ(other.steps(), 1);
  nn::Adam wrong({a.detach().clone()}, nn::AdamOptions{});
  EXPECT_THROW(wrong.load(in, "test"), Error);
}

TEST(Gradients, ClipMatchesLibTorchAndLeavesSmallGradients) {
  torch::manual_seed(1);
  std::vector<torch::Tensor> ours, theirs;
  for (int i = 0; i < 3; ++i) {
    auto p = torch::randn({10});
    ours.push_back(p.clone().set_requires_grad(true));
    theirs.push_back(p.clone().set_requires_grad(true));
    const auto g = torch::randn({10}) * 5.0;
    ours.back().mutable_grad() = g.clone();
    theirs.back().mutable_grad() = g.clone();
  }
  nn::clip_grad_norm(ours, 1.0);
  torch::nn::utils::clip_grad_norm_(theirs, 1.0);
  double total = 0.0;
  for (size_t i = 0; i < ours.size(); ++i) {
    EXPECT_TRUE(torch::allclose(ours[i].grad(), theirs[i].grad(), 1e-6, 1e-7));
    total += ours[i].grad().square().sum().item<double>();
  }
  EXPECT_NEAR(std::sqrt(total), 1.0, 1e-5);
  // Below the bound, or with the clip off, nothing changes.
  const auto before = ours[0].grad().clone();
  nn::clip_grad_norm(ours, 10.0);
  EXPECT_TRUE(torch::equal(before, ours[0].grad()));
  nn::clip_grad_norm(ours, 0.0);
  EXPECT_TRUE(torch::equal(before, ours[0].grad()));
  nn::set_grads_to_none(ours);
  EXPECT_FALSE(ours[0].grad().defined());
}

TEST(Gradients, ClipOfLargeFloatAndOfOtherGradientsMatchesLibTorch) {
  torch::manual_seed(2);
  // Sizes across the vectorised blocks and their tails; a parameter without a gradient; then the
  // tensor path: a double gradient, and a non-contiguous one.
  for (const bool dense_float : {true, false}) {
    std::vector<torch::Tensor> ours, theirs;
    for (const int64_t n : {1, 17, 4096, 4113, 70000}) {
      auto p = torch::randn({n}, dense_float || n != 17 ? torch::kFloat : torch::kDouble);
      ours.push_back(p.clone().set_requires_grad(true));
      theirs.push_back(p.clone().set_requires_grad(true));
      auto g = torch::randn({n}, p.options()) * 3.0;
      ours.back().mutable_grad() = dense_float || n != 4113 ? g.clone() : torch::stack({g, g}, 1).select(1, 0);
      theirs.back().mutable_grad() = g.clone();
    }
    ours.push_back(torch::zeros({3}).set_requires_grad(true));
    theirs.push_back(torch::zeros({3}).set_requires_grad(true));
    nn::clip_grad_norm(ours, 2.5);
    torch::nn::utils::clip_grad_norm_(theirs, 2.5);
    for (size_t i = 0; i < ours.size(); ++i) {
      ASSERT_EQ(ours[i].grad().defined(), theirs[i].grad().defined());
      if (ours[i].grad().defined()) {
        EXPECT_TRUE(torch::allclose(ours[i].grad(), theirs[i].grad(), 1e-5, 1e-7)) << i;
      }
    }
  }
}
