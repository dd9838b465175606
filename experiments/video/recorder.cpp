#include "experiments/video/recorder.h"

#include <filesystem>

#include <fmt/format.h>

#include "experiments/video/caption.h"

namespace fs = std::filesystem;

namespace cdm::experiments::video {

Recorder::Recorder(RecorderOptions options) : options_(std::move(options)) {
  if (!options_.file_name) {
    options_.file_name = [](int episode) { return fmt::format("rl-video-episode-{}.mp4", episode); };
  }
}

Recorder::~Recorder() = default;

void Recorder::prepare(const envs::Env& env) {
  if (scene_) return;
  const Size d = default_size(env);
  scene_ = make_scene(env, options_.width > 0 ? options_.width : d.width, options_.height > 0 ? options_.height : d.height);
  frame_ = Frame(scene_->width(), scene_->height());
}

void Recorder::failed(const std::exception& e) {
  writer_.reset();
  if (!options_.on_error) throw;
  stopped_ = true;
  options_.on_error(e.what());
}

void Recorder::film(const envs::Env& env, int step, double episode_return) {
  scene_->draw(env, frame_);
  draw_caption(frame_, fmt::format("return {:.2f}  step {}", episode_return, step));
  writer_->write(frame_);
}

void Recorder::episode_start(int episode, const envs::Env& env) {
  if (stopped_ || episode >= options_.episodes) return;
  try {
    prepare(env);
    fs::create_directories(options_.dir);
    path_ = (fs::path(options_.dir) / options_.file_name(episode)).string();
    const double fps = options_.fps > 0 ? options_.fps : 1.0 / env.spec().dt;
    writer_ = std::make_unique<VideoWriter>(path_, scene_->width(), scene_->height(), fps);
    film(env, 0, 0.0);
  } catch (const std::exception& e) {
    failed(e);
  }
}

void Recorder::step(int, int step, const envs::Env& env, const envs::StepInfo&, double episode_return) {
  if (!writer_) return;
  try {
    film(env, step, episode_return);
  } catch (const std::exception& e) {
    failed(e);
  }
}

void Recorder::episode_end(int, int steps, double episode_return) {
  if (!writer_) return;
  try {
    writer_->close();
    recorded_.push_back({path_, steps, writer_->frames(), episode_return});
    writer_.reset();
  } catch (const std::exception& e) {
    failed(e);
  }
}

}  // namespace cdm::experiments::video
