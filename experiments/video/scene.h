#pragma once
// Pictures of an environment's current state, as Gymnasium draws them: MuJoCo's own renderer on
// an offscreen OpenGL context for the MuJoCo tasks (mujoco_scene.cpp), Cairo for Pendulum and
// CartPole (classic_scene.cpp).

#include <memory>

#include "cdm/core/error.h"
#include "envs/env.h"
#include "experiments/video/frame.h"

namespace cdm::experiments::video {

// Rendering is not possible here (no offscreen OpenGL, an environment without a picture, a bad
// size); the message says what is missing.
class RenderError : public Error {
 public:
  using Error::Error;
};

class Scene {
 public:
  virtual ~Scene() = default;
  // Draws `env`'s current state into `frame` (of the scene's size).
  virtual void draw(const envs::Env& env, Frame& frame) = 0;
  int width() const { return width_; }
  int height() const { return height_; }

 protected:
  Scene(int width, int height) : width_(width), height_(height) {}

 private:
  int width_, height_;
};

// Gymnasium's picture size of an environment (render_mode="rgb_array"): 480 × 480 for the MuJoCo
// tasks, 500 × 500 for Pendulum, 600 × 400 for CartPole.
struct Size {
  int width = 0, height = 0;
};
Size default_size(const envs::Env& env);

// A scene for `env` of width × height pixels (even numbers from 16 to 4096, as H.264 needs them);
// throws RenderError when `env` has no picture or no renderer can be made here.
std::unique_ptr<Scene> make_scene(const envs::Env& env, int width, int height);

// The MuJoCo scene and the classic one, for make_scene().
std::unique_ptr<Scene> make_mujoco_scene(const envs::Env& env, int width, int height);
std::unique_ptr<Scene> make_classic_scene(const envs::Env& env, int width, int height);

}  // namespace cdm::experiments::video
