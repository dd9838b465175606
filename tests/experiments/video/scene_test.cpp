#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "envs/registry.h"
#include "experiments/video/caption.h"
#include "experiments/video/scene.h"
#include "tests/experiments/video/probe.h"

using namespace cdm;
using experiments::video::Frame;
using experiments::video::make_scene;
using experiments::video::RenderError;
using ::testing::HasSubstr;

namespace {

std::array<int, 3> pixel(const Frame& f, int x, int y) {
  const size_t i = (static_cast<size_t>(y) * f.width + x) * 3;
  return {f.rgb[i], f.rgb[i + 1], f.rgb[i + 2]};
}

Frame drawn(const std::string& env_name, const std::vector<double>& state, int w, int h) {
  auto env = envs::make_env(env_name);
  env->reset(0);
  env->set_state(state);
  auto scene = make_scene(*env, w, h);
  Frame f(w, h);
  scene->draw(*env, f);
  return f;
}

}  // namespace

TEST(ClassicScene, ThePendulumRodPointsUpAtZeroAndLeftAtAQuarterTurn) {
  // Gymnasium's pendulum.py: 500 × 500, the pivot in the centre, the rod 1 of 2.2 units up to the
  // edge (113.6 px), θ counter-clockwise from upright, in (204, 77, 77).
  const std::array<int, 3> rod{204, 77, 77};
  const auto up = drawn("pendulum", {0.0, 0.0}, 500, 500);
  EXPECT_EQ(pixel(up, 250, 250 - 80), rod);
  EXPECT_EQ(pixel(up, 250, 250 + 80), (std::array<int, 3>{255, 255, 255}));
  const auto left = drawn("pendulum", {M_PI / 2, 0.0}, 500, 500);
  EXPECT_EQ(pixel(left, 250 - 80, 250), rod);
  EXPECT_EQ(pixel(left, 250, 250 - 80), (std::array<int, 3>{255, 255, 255}));
  EXPECT_EQ(pixel(up, 250, 250), (std::array<int, 3>{0, 0, 0}));  // the axle
}

TEST(ClassicScene, TheCartMovesWithXAndThePoleTiltsClockwiseWithTheta) {
  // cartpole.py: 600 × 400, 125 px per metre, the cart's top 100 px above the bottom edge, the pole
  // 125 px long in (202, 152, 101), tilted clockwise by θ.
  const std::array<int, 3> pole{202, 152, 101};
  const auto centred = drawn("cartpole_continuous", {0.0, 0.0, 0.0, 0.0}, 600, 400);
  EXPECT_EQ(pixel(centred, 300, 400 - 100 - 80), pole);
  EXPECT_EQ(pixel(centred, 300, 400 - 100 + 5), (std::array<int, 3>{0, 0, 0}));  // the cart
  const auto moved = drawn("cartpole_continuous", {1.0, 0.0, 0.0, 0.0}, 600, 400);
  EXPECT_EQ(pixel(moved, 300 + 125, 400 - 100 + 5), (std::array<int, 3>{0, 0, 0}));
  EXPECT_EQ(pixel(moved, 300, 400 - 100 + 5), (std::array<int, 3>{255, 255, 255}));
  const auto tilted = drawn("cartpole_continuous", {0.0, 0.0, 0.5, 0.0}, 600, 400);
  const int dy = 80;  // along the pole from the axle, 7.5 px above the cart's top
  EXPECT_EQ(pixel(tilted, 300 + static_cast<int>(std::round((dy + 7.5) * std::sin(0.5))),
                  400 - 100 - 7 - static_cast<int>(std::round((dy + 7.5) * std::cos(0.5)))),
            pole);
}

TEST(ClassicScene, APictureOfAnotherSizeIsScaledAndCentred) {
  const auto small = drawn("pendulum", {0.0, 0.0}, 100, 60);
  // The 500 × 500 canvas at 60 / 500 in the middle: the pivot at (50, 30), the rod above it (13.6 px).
  EXPECT_NE(pixel(small, 50, 30), (std::array<int, 3>{255, 255, 255}));
  EXPECT_EQ(pixel(small, 50, 30 - 10), (std::array<int, 3>{204, 77, 77}));
  EXPECT_EQ(pixel(small, 50, 30 + 10), (std::array<int, 3>{255, 255, 255}));
  EXPECT_EQ(pixel(small, 5, 30), (std::array<int, 3>{255, 255, 255}));
}

TEST(MujocoScene, EachTaskIsDrawnAndItsPictureFollowsTheState) {
  for (const std::string name : {"reacher", "half_cheetah", "walker2d"}) {
    SCOPED_TRACE(name);
    auto env = envs::make_env(name);
    env->reset(1);
    auto scene = make_scene(*env, 96, 64);
    Frame start(96, 64), later(96, 64);
    scene->draw(*env, start);
    std::vector<double> action(env->spec().act_dim, 0.8);
    for (int t = 0; t < 30; ++t) env->step(action);
    scene->draw(*env, later);
    EXPECT_GT(test::pixel_std(start.rgb), 10.0);
    EXPECT_GT(test::pixel_std(later.rgb), 10.0);
    size_t changed = 0;
    for (size_t i = 0; i < start.rgb.size(); ++i) changed += start.rgb[i] != later.rgb[i];
    EXPECT_GT(changed, 50u);  // Reacher's arm is a few pixels wide at this size
    // The same state draws the same picture.
    Frame again(96, 64);
    scene->draw(*env, again);
    EXPECT_EQ(again.rgb, later.rgb);
  }
}

TEST(Scene, SizesH264CannotEncodeAreRefusedWithTheReason) {
  auto env = envs::make_env("pendulum");
  try {
    make_scene(*env, 101, 80);
    FAIL() << "no error";
  } catch (const RenderError& e) {
    EXPECT_THAT(e.what(), HasSubstr("a video width of 101 pixels: give an even number from 16 to 4096"));
  }
  EXPECT_THROW(make_scene(*env, 64, 8), RenderError);
}

TEST(Caption, TheTextIsDrawnInTheTopLeftCornerOnly) {
  Frame f(200, 100);
  std::fill(f.rgb.begin(), f.rgb.end(), 200);
  const auto before = f.rgb;
  experiments::video::draw_caption(f, "return -12.30  step 7");
  size_t corner = 0, elsewhere = 0;
  for (int y = 0; y < f.height; ++y) {
    for (int x = 0; x < f.width; ++x) {
      const size_t i = (static_cast<size_t>(y) * f.width + x) * 3;
      const bool differs = f.rgb[i] != before[i];
      (y < 20 ? corner : elsewhere) += differs;
    }
  }
  EXPECT_GT(corner, 500u);
  EXPECT_EQ(elsewhere, 0u);
  // The text itself is drawn (a font was found), not only its band: another text, other pixels.
  Frame g(200, 100);
  std::fill(g.rgb.begin(), g.rgb.end(), 200);
  experiments::video::draw_caption(g, "return -98.70  step 7");
  size_t differ = 0;
  for (size_t i = 0; i < f.rgb.size(); ++i) differ += f.rgb[i] != g.rgb[i];
  EXPECT_GT(differ, 30u);
}

TEST(MujocoScene, ASceneKeepsDrawingAfterAnotherIsGone) {
  // Every scene's context lives on the one EGL display of the process: ending one scene must not
  // end the display under the others.
  auto env = envs::make_env("half_cheetah");
  env->reset(2);
  auto kept = make_scene(*env, 64, 64);
  Frame before(64, 64), after(64, 64);
  kept->draw(*env, before);
  {
    auto other = make_scene(*env, 32, 32);
    Frame f(32, 32);
    other->draw(*env, f);
  }
  kept->draw(*env, after);
  EXPECT_EQ(after.rgb, before.rgb);
}
