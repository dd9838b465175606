#pragma once
// Films evaluation episodes: an agents::EvaluationObserver that draws every state of the episodes
// it records (the start state and the state after each step, as Gymnasium's RecordVideo does) with
// the return so far and the step in a corner, and writes one MP4 per episode.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cdm/agents/evaluation.h"
#include "experiments/video/scene.h"
#include "experiments/video/video_writer.h"

namespace cdm::experiments::video {

struct RecorderOptions {
  std::string dir;      // where the videos go (created when missing)
  int episodes = 1;     // the first `episodes` episodes of each evaluation are filmed
  int width = 0;        // 0: Gymnasium's size for the environment (default_size)
  int height = 0;
  double fps = 0.0;     // 0: one frame per env step of simulated time (1 / dt), Gymnasium's render_fps
  // The file name of episode `episode` of the current evaluation ("rl-video-episode-<episode>.mp4").
  std::function<std::string(int episode)> file_name;
  // When set, a failure is passed here and filming stops; otherwise it is thrown (RenderError).
  std::function<void(const std::string& message)> on_error;
};

struct RecordedEpisode {
  std::string path;
  int steps = 0;   // env steps of the episode
  int frames = 0;  // steps + 1
  double episode_return = 0.0;
};

class Recorder : public agents::EvaluationObserver {
 public:
  explicit Recorder(RecorderOptions options);
  ~Recorder() override;

  // Makes the scene for `env` now (the first episode would otherwise): a machine that cannot render
  // fails here, before anything is filmed.
  void prepare(const envs::Env& env);

  void episode_start(int episode, const envs::Env& env) override;
  void step(int episode, int step, const envs::Env& env, const envs::StepInfo& info, double episode_return) override;
  void episode_end(int episode, int steps, double episode_return) override;

  // The episodes written so far, in order.
  const std::vector<RecordedEpisode>& recorded() const { return recorded_; }

 private:
  void film(const envs::Env& env, int step, double episode_return);
  void failed(const std::exception& e);

  RecorderOptions options_;
  std::unique_ptr<Scene> scene_;
  std::unique_ptr<VideoWriter> writer_;
  std::string path_;
  Frame frame_;
  bool stopped_ = false;
  std::vector<RecordedEpisode> recorded_;
};

}  // namespace cdm::experiments::video
