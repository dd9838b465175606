// PETS: candidate values through the model (rewards after a predicted termination are zero), its
// settings' errors, reproducible evaluation.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "baselines/pets/pets.h"
#include "cdm/core/config.h"
#include "experiments/algorithms.h"
#include "tests/support/error_of.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using ::testing::HasSubstr;
using test::error_of;

namespace {

// The model predicts Δx = `dx` for the cart position (observation 0) and nothing else.
void predict_position_change(baselines::Pets& pets, double dx) {
  torch::NoGradGuard no_grad;
  auto model = pets.model();
  for (const auto& p : model->named_parameters()) {
    if (p.key() == "out.weight") p.value().zero_();
    if (p.key() == "out.bias") {
      p.value().zero_();
      p.value().select(2, 0).fill_(dx);
    }
    if (p.key() == "max_logvar") p.value().fill_(-30);
    if (p.key() == "min_logvar") p.value().fill_(-40);
  }
}

}  // namespace

TEST(Pets, RewardsAfterAPredictedTerminationAreZero) {
  auto config = test::tiny_config("cartpole_continuous", "pets");
  baselines::Pets pets(config, torch::kCPU);
  const int H = config.settings<baselines::PetsSettings>().planner.horizon;
  const auto obs = torch::zeros({4});
  const auto seqs = torch::zeros({6, H, 1});
  // Staying put: the pole stays up, reward 1 per step.
  predict_position_change(pets, 0.0);
  EXPECT_TRUE(torch::allclose(pets.sequence_values(obs, seqs), torch::full({6}, double(H))));
  // The cart leaves the track in the first step: that step's reward counts, none after it.
  predict_position_change(pets, 10.0);
  const auto v = pets.sequence_values(obs, seqs);
  const auto& env = pets.runner().env();
  const auto next = torch::tensor({10.0f, 0.0f, 0.0f, 0.0f}).view({1, 4});
  ASSERT_TRUE(env.terminated(next)[0].item<bool>());
  const double r0 = env.reward(obs.view({1, 4}), torch::zeros({1, 1}), next)[0].item<double>();
  EXPECT_TRUE(torch::allclose(v, torch::full({6}, r0))) << v;
  EXPECT_EQ(pets.model_transitions(), 2 * 6 * H * config.settings<baselines::PetsSettings>().planner.particles);
}

TEST(Pets, ConfigErrorsNameTheKey) {
  auto c = experiments::make_run_config("pets");
  config::apply_override(c, "model.members=4");
  EXPECT_THAT(error_of([&] { config::validate_all(c); }), HasSubstr("'model.elites'"));
  auto d = experiments::make_run_config("pets");
  EXPECT_THAT(error_of([&] { config::apply_override(d, "planner.horizon=0"); }), HasSubstr("planner.horizon"));
  auto e = experiments::make_run_config("pets");
  config::apply_override(e, "planner.population=10");
  EXPECT_THAT(error_of([&] { config::validate_all(e); }), HasSubstr("'planner.population'"));
}

TEST(Pets, PlansAfterTheWarmUpAndEvaluatesReproducibly) {
  auto config = test::tiny_config("pendulum", "pets");
  config.steps = 400;
  baselines::Pets pets(config, torch::kCPU);
  agents::IterationStats s;
  while (pets.env_steps() < 400) s = pets.iterate();
  EXPECT_TRUE(std::isfinite(s.value("model_loss")));
  EXPECT_GT(s.value("plan_ms"), 0.0);
  EXPECT_GT(s.value("model_transitions_per_s"), 0.0);
  // 100 planned steps × population 20 × particles 2 × horizon 5 × 2 CEM iterations.
  EXPECT_EQ(pets.model_transitions(), 100 * 20 * 2 * 5 * 2);
  const auto torch_state = at::detail::getDefaultCPUGenerator().get_state();
  const auto a = pets.evaluate(1, 11), b = pets.evaluate(1, 11);
  EXPECT_EQ(a.mean, b.mean);
  // Evaluating leaves LibTorch's stream (the training's) as it was.
  EXPECT_TRUE(torch::equal(torch_state, at::detail::getDefaultCPUGenerator().get_state()));
}
