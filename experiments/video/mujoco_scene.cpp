// The MuJoCo tasks drawn by MuJoCo's renderer (mjv_updateScene, mjr_render) into an offscreen
// framebuffer of an OpenGL context made with EGL, which needs no display: Mesa's surfaceless
// platform (software rendering, llvmpipe) where there is no GPU, a GPU's EGL device where there is.
//
// The picture is Gymnasium's v4 one. Its models carry visual elements the physics models of
// envs/assets do not (a skybox, a checkered floor, a light, a `track` camera), so the scene draws
// from a copy of the task's model with those elements added: the same bodies, joints and geoms in
// the same order, so the task's qpos and qvel give the same kinematics. HalfCheetah and Walker2d
// are filmed by the `track` camera of Gymnasium's models (mode trackcom: a fixed offset from the
// torso's subtree centre of mass, looking along +y), Reacher by Gymnasium's free camera (looking
// at the median geom position from the model's extent, MuJoCo's default azimuth and elevation).

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <map>
#include <vector>

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include "envs/mujoco_env.h"
#include "experiments/video/scene.h"

namespace cdm::experiments::video {
namespace {

// Textures, material and light of Gymnasium's half_cheetah.xml and walker2d.xml.
constexpr const char* kVisualElements = R"(
  <asset>
    <texture type="skybox" builtin="gradient" rgb1=".4 .5 .6" rgb2="0 0 0" width="100" height="100"/>
    <texture name="cdm_texplane" type="2d" builtin="checker" rgb1="0 0 0" rgb2="0.8 0.8 0.8" width="100" height="100"/>
    <material name="cdm_floor" reflectance="0.5" shininess="1" specular="1" texrepeat="60 60" texture="cdm_texplane"/>
  </asset>
  <worldbody>
    <light cutoff="100" diffuse="1 1 1" dir="-0 0 -1.3" directional="true" exponent="1" pos="0 0 1.3" specular=".1 .1 .1"/>
  </worldbody>
)";

// The `track` cameras of Gymnasium's models: position in the torso's frame.
const std::map<std::string, std::array<double, 3>>& track_cameras() {
  static const std::map<std::string, std::array<double, 3>> cameras{
      {"half_cheetah", {0.0, -3.0, 0.3}}, {"walker2d", {0.0, -3.0, -0.25}}, {"walker2d_v5", {0.0, -3.0, -0.25}}};
  return cameras;
}

std::string egl_error(const char* call) { return fmt::format("{} failed (EGL error 0x{:x})", call, eglGetError()); }

// An OpenGL context without a window.
class EglContext {
 public:
  EglContext() {
    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display) {
      display_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    }
    if (display_ == EGL_NO_DISPLAY) display_ = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, nullptr, nullptr)) {
      fail(display_ == EGL_NO_DISPLAY ? "no EGL display" : egl_error("eglInitialize"));
    }
    // MuJoCo draws into its own framebuffer object; the configuration needs no window (EGL's
    // default surface type), only desktop OpenGL.
    const EGLint attributes[] = {EGL_RED_SIZE,     8,  EGL_GREEN_SIZE,   8,
                                 EGL_BLUE_SIZE,    8,  EGL_DEPTH_SIZE,   24,
                                 EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                 EGL_NONE};
    EGLConfig config;
    EGLint count = 0;
    if (!eglChooseConfig(display_, attributes, &config, 1, &count) || count < 1) {
      fail("no EGL configuration with 8-bit colour, a 24-bit depth buffer and desktop OpenGL");
    }
    if (!eglBindAPI(EGL_OPENGL_API)) fail(egl_error("eglBindAPI(EGL_OPENGL_API)"));
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
    if (context_ == EGL_NO_CONTEXT) fail(egl_error("eglCreateContext"));
    make_current();
  }
  // The display stays initialised: EGL hands every caller of a platform the same display, and
  // eglTerminate would end it under every other context of the process.
  ~EglContext() {
    if (context_ != EGL_NO_CONTEXT) {
      eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display_, context_);
    }
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void make_current() {
    if (!try_make_current()) fail(egl_error("eglMakeCurrent"));
  }
  bool try_make_current() noexcept {
    return eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) == EGL_TRUE;
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
    throw RenderError(fmt::format("no offscreen OpenGL context for MuJoCo's renderer: {}; rendering needs EGL "
                                  "with desktop OpenGL, on Debian the packages libegl1, libegl-mesa0 and "
                                  "libgl1-mesa-dri (cmake/setup.sh installs them)",
                                  what));
  }

  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

struct ModelDeleter {
  void operator()(mjModel* m) const noexcept { mj_deleteModel(m); }
};

// The name under envs/assets of the model `env` simulates ("" for a model from elsewhere).
std::string embedded_name(const envs::MujocoEnv& env) {
  for (const auto& name : envs::embedded_model_names()) {
    if (envs::embedded_model(name).get() == env.model()) return name;
  }
  return "";
}

class MujocoScene : public Scene {
 public:
  MujocoScene(const envs::MujocoEnv& env, int width, int height) : Scene(width, height) {
    const std::string name = embedded_name(env);
    const mjModel* physics = env.model();
    const bool has_floor = mj_name2id(physics, mjOBJ_GEOM, "floor") >= 0;
    if (!name.empty() && has_floor) {
      std::string xml = envs::embedded_model_xml(name);
      const auto end = xml.rfind("</mujoco>");
      if (end == std::string::npos) throw RenderError(fmt::format("model '{}' has no </mujoco> end tag", name));
      xml.insert(end, kVisualElements);
      const auto visual = envs::compile_mjcf(xml, name + "_visual");
      model_.reset(mj_copyModel(nullptr, visual.get()));
      model_->geom_matid[mj_name2id(model_.get(), mjOBJ_GEOM, "floor")] =
          mj_name2id(model_.get(), mjOBJ_MATERIAL, "cdm_floor");
    } else {
      model_.reset(mj_copyModel(nullptr, physics));
    }
    if (model_->nq != physics->nq || model_->nv != physics->nv || model_->nbody != physics->nbody) {
      throw RenderError(fmt::format("the visual copy of model '{}' does not match the simulated one", name));
    }
    model_->vis.global.offwidth = std::max(model_->vis.global.offwidth, width);
    model_->vis.global.offheight = std::max(model_->vis.global.offheight, height);
    data_ = envs::make_mj_data(model_.get());
    mjv_defaultOption(&option_);
    mjv_defaultCamera(&camera_);
    mjv_defaultScene(&scene_);
    mjr_defaultContext(&context_);
    mjv_makeScene(model_.get(), &scene_, 2000);
    try {
      gl_.make_current();
      mjr_makeContext(model_.get(), &context_, mjFONTSCALE_150);
      mjr_setBuffer(mjFB_OFFSCREEN, &context_);
    } catch (const RenderError&) {
      throw;
    } catch (const std::exception& e) {
      mjr_freeContext(&context_);
      mjv_freeScene(&scene_);
      throw RenderError(fmt::format("MuJoCo's renderer could not start on the offscreen context: {}", e.what()));
    }
    if (context_.currentBuffer != mjFB_OFFSCREEN) {
      mjr_freeContext(&context_);
      mjv_freeScene(&scene_);
      throw RenderError("MuJoCo's renderer has no offscreen framebuffer on this OpenGL context");
    }
    const auto track = track_cameras().find(name);
    if (track != track_cameras().end() && !name.empty() && has_floor) {
      torso_ = mj_name2id(model_.get(), mjOBJ_BODY, "torso");
      if (torso_ < 0) throw RenderError(fmt::format("model '{}' has no torso body to track", name));
      // The camera's offset from the torso's subtree centre of mass, fixed at qpos0 (trackcom).
      mj_forward(model_.get(), data_.get());
      for (int i = 0; i < 3; ++i) {
        track_offset_[i] = data_->xpos[3 * torso_ + i] + track->second[i] - data_->subtree_com[3 * torso_ + i];
      }
    }
    pixels_.resize(static_cast<size_t>(width) * height * 3);
  }

  ~MujocoScene() override {
    if (gl_.try_make_current()) mjr_freeContext(&context_);  // its GL objects live in this context
    mjv_freeScene(&scene_);
  }

  void draw(const envs::Env& env, Frame& frame) override {
    const envs::MujocoEnv* task = envs::find_mujoco_env(env);
    if (!task) throw RenderError(fmt::format("environment '{}' is not a MuJoCo task", env.spec().name));
    const mjData* d = task->data();
    std::memcpy(data_->qpos, d->qpos, sizeof(mjtNum) * model_->nq);
    std::memcpy(data_->qvel, d->qvel, sizeof(mjtNum) * model_->nv);
    data_->time = d->time;
    mj_forward(model_.get(), data_.get());
    place_camera();
    gl_.make_current();
    mjv_updateScene(model_.get(), data_.get(), &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
    const mjrRect viewport{0, 0, width(), height()};
    mjr_render(viewport, &scene_, &context_);
    mjr_readPixels(pixels_.data(), nullptr, viewport, &context_);
    // OpenGL's rows run bottom to top.
    const size_t row = static_cast<size_t>(width()) * 3;
    for (int y = 0; y < height(); ++y) {
      std::memcpy(frame.rgb.data() + static_cast<size_t>(y) * row,
                  pixels_.data() + static_cast<size_t>(height() - 1 - y) * row, row);
    }
  }

 private:
  void place_camera() {
    camera_.type = mjCAMERA_FREE;
    if (torso_ >= 0) {
      // A free camera looking along +y from the track camera's position: azimuth 90°, elevation 0.
      constexpr double kDistance = 3.0;
      camera_.azimuth = 90.0;
      camera_.elevation = 0.0;
      camera_.distance = kDistance;
      for (int i = 0; i < 3; ++i) camera_.lookat[i] = data_->subtree_com[3 * torso_ + i] + track_offset_[i];
      camera_.lookat[1] += kDistance;
    } else if (!free_camera_placed_) {
      // Gymnasium's OffScreenViewer: the median geom position, the model's extent, set once.
      for (int i = 0; i < 3; ++i) {
        std::vector<double> v;
        for (int g = 0; g < model_->ngeom; ++g) v.push_back(data_->geom_xpos[3 * g + i]);
        std::sort(v.begin(), v.end());
        const size_t n = v.size();
        camera_.lookat[i] = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
      }
      camera_.distance = model_->stat.extent;
      free_camera_placed_ = true;
    }
  }

  EglContext gl_;
  std::unique_ptr<mjModel, ModelDeleter> model_;
  envs::MjDataPtr data_;
  mjvOption option_{};
  mjvCamera camera_{};
  mjvScene scene_{};
  mjrContext context_{};
  int torso_ = -1;
  std::array<double, 3> track_offset_{};
  bool free_camera_placed_ = false;
  std::vector<unsigned char> pixels_;
};

}  // namespace

std::unique_ptr<Scene> make_mujoco_scene(const envs::Env& env, int width, int height) {
  const envs::MujocoEnv* task = envs::find_mujoco_env(env);
  if (!task) throw RenderError(fmt::format("environment '{}' is not a MuJoCo task", env.spec().name));
  return std::make_unique<MujocoScene>(*task, width, height);
}

}  // namespace cdm::experiments::video
