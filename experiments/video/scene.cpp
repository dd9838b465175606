#include "experiments/video/scene.h"

#include <fmt/format.h>

#include "envs/mujoco_env.h"

namespace cdm::experiments::video {

Size default_size(const envs::Env& env) {
  if (envs::find_mujoco_env(env)) return {480, 480};
  const auto& name = env.spec().name;
  if (name == "pendulum") return {500, 500};
  if (name == "cartpole_continuous") return {600, 400};
  return {480, 480};
}

std::unique_ptr<Scene> make_scene(const envs::Env& env, int width, int height) {
  for (const auto& [what, v] : {std::pair{"width", width}, std::pair{"height", height}}) {
    if (v < 16 || v > 4096 || v % 2 != 0) {
      throw RenderError(fmt::format("a video {} of {} pixels: give an even number from 16 to 4096 (H.264 frames)",
                                    what, v));
    }
  }
  if (envs::find_mujoco_env(env)) return make_mujoco_scene(env, width, height);
  return make_classic_scene(env, width, height);
}

}  // namespace cdm::experiments::video
