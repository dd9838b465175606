#include <optional>

#include <gtest/gtest.h>
#include <torch/cuda.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/ensemble_trainer.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/mlp.h"
#include "envs/pendulum.h"
#include "tests/support/env_transitions.h"
#include "tests/support/gradcheck.h"

using namespace cdm;
using models::DynamicsEnsemble;
using models::DynamicsEnsembleConfig;

TEST(DynamicsEnsemble, ShapesWeightsAndSampling) {
  seed_torch(0);
  DynamicsEnsemble model(3, 1, DynamicsEnsembleConfig{});
  model->eval();
  const auto obs = torch::randn({10, 3}), act = torch::randn({10, 1});
  const auto members = model->predict_members(obs, act);
  ASSERT_EQ(members.sizes(), (std::vector<int64_t>{5, 10, 3}));
  EXPECT_NEAR(model->weights().sum().item<double>(), 1.0, 1e-6);
  EXPECT_TRUE(torch::allclose(model->predict_mean(obs, act), members.mean(0), 1e-5, 1e-6));
  // A random member per row: each row equals one member's prediction.
  const auto s = model->sample_next(obs, act);
  for (int64_t i = 0; i < 10; ++i) {
    bool found = false;
    for (int64_t k = 0; k < 5; ++k) found = found || torch::equal(s[i], members[k][i]);
    EXPECT_TRUE(found) << i;
  }
  EXPECT_EQ(model->variance(obs, act).sizes(), (std::vector<int64_t>{10}));
  // Members are distinct networks.
  EXPECT_FALSE(torch::allclose(members[0], members[1]));
}

TEST(DynamicsEnsemble, BatchNormIsPerMemberAndUsesRunningStatsInEval) {
  seed_torch(1);
  DynamicsEnsembleConfig c;
  c.dropout = 0.0;
  DynamicsEnsemble model(2, 1, c);
  model->train();
  const auto in = torch::randn({5, 64, 3});
  model->forward_normalized(in);
  model->eval();
  const auto a = model->forward_normalized(in.slice(1, 0, 8));
  const auto b = model->forward_normalized(in.slice(1, 0, 16)).slice(1, 0, 8);
  EXPECT_TRUE(torch::allclose(a, b, 1e-5, 1e-6));  // eval output of a row does not depend on the batch
  // Member k's output depends only on member k's input.
  auto in2 = in.clone();
  in2[1].add_(1.0);
  const auto y1 = model->forward_normalized(in), y2 = model->forward_normalized(in2);
  EXPECT_TRUE(torch::equal(y1[0], y2[0]));
  EXPECT_FALSE(torch::equal(y1[1], y2[1]));
}

// Training mode in float32 runs the fused batch-norm/ReLU/dropout node; in float64 the separate
// operations. Without dropout both give the same outputs, gradients and running statistics.
TEST(DynamicsEnsemble, FusedTrainingPathEqualsThePlainOperations) {
  seed_torch(6);
  DynamicsEnsembleConfig c;
  c.dropout = 0.0;
  c.hidden = 32;
  DynamicsEnsemble fused(3, 1, c), plain(3, 1, c);
  {
    torch::NoGradGuard no_grad;
    auto src = fused->named_parameters();
    for (auto& p : plain->named_parameters()) p.value().copy_(src[p.key()]);
  }
  plain->to(torch::kDouble);
  fused->train();
  plain->train();
  const auto in = torch::randn({5, 64, 4});
  const auto y32 = fused->forward_normalized(in);
  const auto y64 = plain->forward_normalized(in.to(torch::kDouble));
  EXPECT_TRUE(torch::allclose(y32.to(torch::kDouble), y64, 1e-4, 1e-4));
  y32.square().sum().backward();
  y64.square().sum().backward();
  auto grads64 = plain->named_parameters();
  for (const auto& p : fused->named_parameters()) {
    if (!p.value().grad().defined()) continue;
    const auto want = grads64[p.key()].grad().to(torch::kFloat);
    EXPECT_TRUE(torch::allclose(p.value().grad(), want, 1e-3, 1e-3)) << p.key();
  }
  auto buffers64 = plain->named_buffers();
  for (const auto& b : fused->named_buffers()) {
    EXPECT_TRUE(torch::allclose(b.value().to(torch::kDouble), buffers64[b.key()], 1e-4, 1e-5)) << b.key();
  }
}

TEST(DynamicsEnsemble, TangentPassIsTheJacobianVectorProduct) {
  seed_torch(4);
  DynamicsEnsembleConfig c;
  c.hidden = 32;
  DynamicsEnsemble model(4, 2, c);
  model->to(torch::kDouble);
  {
    // Non-trivial normalisers and batch-norm statistics.
    torch::NoGradGuard g;
    model->in_std.uniform_(0.5, 2.0);
    model->out_std.uniform_(0.5, 2.0);
    for (auto& item : model->named_buffers()) {
      const auto& name = item.key();
      auto& b = item.value();
      if (name.find("running_var") != std::string::npos) b.uniform_(0.5, 2.0);
      if (name.find("running_mean") != std::string::npos) b.normal_(0.0, 0.3);
    }
  }
  EXPECT_THROW(model->predict_members_tangent(torch::randn({3, 4}), torch::randn({3, 2}), torch::randn({3, 4}),
                                              torch::randn({3, 2})),
               cdm::Error);  // training mode
  model->eval();
  const auto opts = torch::TensorOptions().dtype(torch::kDouble);
  for (const bool shared : {true, false}) {
    const std::vector<int64_t> lead = shared ? std::vector<int64_t>{8} : std::vector<int64_t>{c.members, 8};
    auto with = [&](int64_t w) {
      auto s = lead;
      s.push_back(w);
      return s;
    };
    const auto x = torch::randn(with(4), opts), u = torch::randn(with(2), opts);
    const auto dx = torch::randn(with(4), opts), du = torch::randn(with(2), opts);
    const auto [next, d_next] = model->predict_members_tangent(x, u, dx, du);
    EXPECT_TRUE(torch::allclose(next, model->predict_members(x, u), 0, 1e-12)) << shared;
    const auto xu = torch::cat({x, u}, -1), dxu = torch::cat({dx, du}, -1);
    const auto ref = test::reference_jvp(
        [&](const torch::Tensor& a) { return model->predict_members(a.narrow(-1, 0, 4), a.narrow(-1, 4, 2)); }, xu,
        dxu);
    EXPECT_LT((d_next - ref).abs().max().item<double>(), 1e-10) << shared;
  }
  EXPECT_THROW(model->predict_members_tangent(torch::randn({3, 4}, opts), torch::randn({3, 2}, opts),
                                              torch::randn({2, 4}, opts), torch::randn({3, 2}, opts)),
               cdm::Error);
}

// float32 on the CPU: with the parameters frozen the fused pass (its products have 2B rows: both streams
// stacked), with parameters that record gradients the tensor operations; the two agree in values and
// in the inputs' gradients, with and without batch norm, for shared and per-member inputs.
TEST(DynamicsEnsemble, FusedTangentPassEqualsTheTensorOperations) {
  seed_torch(7);
  for (const bool bn : {true, false}) {
    DynamicsEnsembleConfig c;
    c.hidden = 32;
    c.batch_norm = bn;
    DynamicsEnsemble model(4, 2, c);
    {
      torch::NoGradGuard g;
      model->in_std.uniform_(0.5, 2.0);
      model->out_std.uniform_(0.5, 2.0);
      for (auto& item : model->named_buffers()) {
        if (item.key().find("running_var") != std::string::npos) item.value().uniform_(0.5, 2.0);
        if (item.key().find("running_mean") != std::string::npos) item.value().normal_(0.0, 0.3);
      }
    }
    model->eval();
    for (const bool shared : {true, false}) {
      const int64_t B = 6;
      const std::vector<int64_t> lead = shared ? std::vector<int64_t>{B} : std::vector<int64_t>{c.members, B};
      auto with = [&](int64_t w) {
        auto s = lead;
        s.push_back(w);
        return s;
      };
      const std::vector<torch::Tensor> inputs{torch::randn(with(4)), torch::randn(with(2)), torch::randn(with(4)),
                                              torch::randn(with(2))};
      const auto gy = torch::randn({c.members, B, 4}), gdy = torch::randn({c.members, B, 4});
      auto run = [&](bool frozen, bool& stacked) {
        std::vector<torch::Tensor> in;
        for (const auto& t : inputs) in.push_back(t.clone().requires_grad_(true));
        nn::GemmRecorder recorder;
        std::optional<nn::FrozenParameters> freeze;
        if (frozen) freeze.emplace(*model);
        auto [y, dy] = model->predict_members_tangent(in[0], in[1], in[2], in[3]);
        ((y * gy).sum() + (dy * gdy).sum()).backward();
        stacked = false;
        for (const auto& call : recorder.calls()) stacked = stacked || call.m == 2 * B;
        std::vector<torch::Tensor> out{y.detach(), dy.detach()};
        for (const auto& t : in) out.push_back(t.grad());
        return out;
      };
      bool fused_stacked = false, ops_stacked = false;
      const auto fused = run(true, fused_stacked);
      const auto ops = run(false, ops_stacked);
      if (nn::gemm_backend() == nn::GemmBackend::onednn) {
        EXPECT_TRUE(fused_stacked) << bn << shared;
        EXPECT_FALSE(ops_stacked) << bn << shared;
      }
      for (size_t i = 0; i < fused.size(); ++i) {
        EXPECT_TRUE(torch::allclose(fused[i], ops[i], 1e-4, 1e-5))
            << "output " << i << " bn " << bn << " shared " << shared;
      }
    }
  }
}

TEST(DynamicsEnsemble, FitsPendulumAndIsUncertainOffTheData) {
  seed_torch(2);
  envs::Pendulum env;
  const auto train = cdm::test::collect_transitions(env, 10000, 3, 200);
  const auto test = cdm::test::collect_transitions(env, 2000, 4, 200);
  auto to_f = [](const torch::Tensor& t) { return t.to(torch::kFloat); };
  const auto obs = to_f(train.obs), act = to_f(train.act), next = to_f(train.next_obs);
  DynamicsEnsemble model(3, 1, DynamicsEnsembleConfig{});
  model->fit_normalizers(obs, act, next);
  models::EnsembleTrainer trainer(model, models::OptimizerConfig{});
  Rng rng(5);
  const int64_t K = 5, B = 256, N = obs.size(0);
  for (int step = 0; step < 400; ++step) {
    const auto idx = torch::randint(N, {K, B}, torch::kLong);
    trainer.step(obs.index({idx}), act.index({idx}), next.index({idx}));
  }
  model->eval();
  torch::NoGradGuard g;
  const auto tobs = to_f(test.obs), tact = to_f(test.act), tnext = to_f(test.next_obs);
  const auto pred = model->predict_mean(tobs, tact);
  // Normalised MSE of the state change on held-out transitions.
  const double nmse = ((pred - tnext) / model->out_std).square().mean().item<double>();
  RecordProperty("normalized_mse", std::to_string(nmse));
  EXPECT_LT(nmse, 0.01);
  // Off the data (speeds beyond the ±8 clip, torques beyond ±2) the members disagree more.
  const double on = model->variance(tobs, tact).mean().item<double>();
  auto far_obs = tobs.clone();
  far_obs.select(1, 2).mul_(6.0);
  const double off = model->variance(far_obs, tact * 5).mean().item<double>();
  RecordProperty("variance_on", std::to_string(on));
  RecordProperty("variance_off", std::to_string(off));
  EXPECT_GT(off, 10 * on);
}

TEST(DynamicsEnsemble, SameSeedBitwiseSameTraining) {
  auto run = [] {
    seed_torch(7);
    DynamicsEnsemble model(3, 1, DynamicsEnsembleConfig{});
    models::EnsembleTrainer trainer(model, models::OptimizerConfig{});
    const auto obs = torch::randn({5, 64, 3}), act = torch::randn({5, 64, 1}), next = torch::randn({5, 64, 3});
    for (int i = 0; i < 5; ++i) trainer.step(obs, act, next);
    model->eval();
    return model->predict_members(obs[0], act[0]);
  };
  EXPECT_TRUE(torch::equal(run(), run()));
}

TEST(DynamicsEnsemble, ModelNoiseIsScaledByTheStatesStdAndSparesTheLinearisation) {
  seed_torch(7);
  DynamicsEnsembleConfig c;
  c.noise = 0.5;
  DynamicsEnsemble model(2, 1, c);
  // States with std (1, 10) per dimension.
  const auto obs = torch::randn({4000, 2}) * torch::tensor({1.0f, 10.0f});
  const auto act = torch::randn({4000, 1});
  model->fit_normalizers(obs, act, obs + 0.1 * torch::randn({4000, 2}));
  model->eval();
  const auto x = obs.slice(0, 0, 1).expand({20000, 2}).contiguous();
  const auto u = act.slice(0, 0, 1).expand({20000, 1}).contiguous();
  const auto clean = (model->predict_members(x, u) * model->weights().view({-1, 1, 1})).sum(0);
  const auto noise = model->predict_mean(x, u) - clean;
  const auto std = noise.std(0);
  EXPECT_NEAR(std[0].item<double>(), 0.5 * model->in_std[0].item<double>(), 0.03 * 0.5);
  EXPECT_NEAR(std[1].item<double>(), 0.5 * model->in_std[1].item<double>(), 0.03 * 5.0);
  EXPECT_NEAR(model->in_std[1].item<double>() / model->in_std[0].item<double>(), 10.0, 1.0);
  // Random-member sampling is perturbed too; the members' predictions are not.
  EXPECT_GT((model->sample_next(x, u) - model->predict_members(x, u)[0]).abs().max().item<double>(), 1.0);
  EXPECT_TRUE(torch::equal(model->predict_members(x, u), model->predict_members(x, u)));
}

TEST(DynamicsEnsemble, AConstantInputIsCentredButNotScaledAndTheMetricDoesTheSame) {
  // Column 1 of the observations never varies (Reacher's fingertip-to-target height): a displacement
  // of 1e-3 along it stays 1e-3 in the network's input (and in the tangent) instead of growing to 1e3.
  seed_torch(8);
  DynamicsEnsembleConfig c;
  c.members = 2;
  c.hidden = 16;
  DynamicsEnsemble model(2, 1, c);
  const auto x = torch::linspace(-1.0, 1.0, 50);
  const auto obs = torch::stack({x, torch::full({50}, 0.25)}, 1), act = (2 * x).unsqueeze(1);
  model->fit_normalizers(obs, act, obs + torch::stack({0.1 * x, torch::zeros({50})}, 1));
  const auto in = model->normalize_input(torch::tensor({{0.5, 0.251}}), torch::tensor({{1.0}}));
  const double sd = x.std(/*unbiased=*/false).item<double>();
  EXPECT_NEAR(in[0][0].item<double>(), 0.5 / sd, 1e-4);
  EXPECT_NEAR(in[0][1].item<double>(), 0.001, 1e-6);
  EXPECT_LT(model->in_std[1].item<double>(), 1e-5);  // the measured spread stays (the noise scale)
  model->eval();
  const auto [next, d_next] = model->predict_members_tangent(obs.slice(0, 0, 4), act.slice(0, 0, 4),
                                                             torch::tensor({{0.0, 1.0}}).expand({4, 2}),
                                                             torch::zeros({4, 1}));
  EXPECT_LT(d_next.abs().max().item<double>(), 1e3);

  models::ContractionMetric metric(2, models::ContractionMetricConfig{});
  metric->set_input_normalization(torch::tensor({0.0, 0.25}), torch::tensor({0.5, 0.0}));
  EXPECT_DOUBLE_EQ(metric->in_std[0].item<double>(), 0.5);
  EXPECT_DOUBLE_EQ(metric->in_std[1].item<double>(), 1.0);
}

// The ensemble and the metric moved to a GPU give the CPU's predictions, tangents and metric values
// (float32, rounding only), and a training step there keeps every parameter and buffer on the device.
TEST(DynamicsEnsemble, GpuMatchesTheCpu_CUDA) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA device";
  const torch::Device cuda(torch::kCUDA, 0);
  seed_torch(8);
  DynamicsEnsembleConfig c;
  c.hidden = 64;
  DynamicsEnsemble model(4, 2, c);
  models::ContractionMetric metric(4, models::ContractionMetricConfig{});
  model->eval();
  const auto x = torch::randn({32, 4}), u = torch::randn({32, 2});
  const auto dx = torch::randn({32, 4}), du = torch::randn({32, 2});
  const auto [next, d_next] = model->predict_members_tangent(x, u, dx, du);
  const auto m = metric->forward(x);
  model->to(cuda);
  metric->to(cuda);
  const auto [next_g, d_next_g] = model->predict_members_tangent(x.to(cuda), u.to(cuda), dx.to(cuda), du.to(cuda));
  EXPECT_TRUE(torch::allclose(next, next_g.cpu(), 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(d_next, d_next_g.cpu(), 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(m, metric->forward(x.to(cuda)).cpu(), 1e-4, 1e-5));
  model->train();
  models::EnsembleTrainer trainer(model, models::OptimizerConfig{});
  const auto obs = torch::randn({c.members, 64, 4}, cuda), act = torch::randn({c.members, 64, 2}, cuda);
  const double loss = trainer.step(obs, act, obs + 0.1 * torch::randn_like(obs));
  EXPECT_TRUE(std::isfinite(loss));
  for (const auto& p : model->parameters()) EXPECT_TRUE(p.device().is_cuda());
  for (const auto& b : model->buffers()) EXPECT_TRUE(b.device().is_cuda());
}
