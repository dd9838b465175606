// `cdm render`: film the deterministic policy of a run's latest checkpoint, one MP4 per episode.

#include <filesystem>
#include <optional>
#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cdm/agents/evaluation.h"
#include "cdm/core/device.h"
#include "envs/registry.h"
#include "experiments/algorithms.h"
#include "experiments/commands/commands.h"
#include "experiments/run.h"
#include "experiments/video/recorder.h"

namespace fs = std::filesystem;

namespace cdm::experiments {
namespace {

struct RenderArgs {
  std::string run;
  int episodes = 1;
  std::optional<uint64_t> seed;  // default: the run's evaluation seed
  std::string out;               // default: RUN/videos
  int width = 0, height = 0;     // default: Gymnasium's size for the environment
  double fps = 0.0;              // default: the environment's 1 / dt
  std::string device;
};

int run_render(const RenderArgs& a, std::ostream& out) {
  auto cfg = load_run_config(a.run);
  if (!a.device.empty()) cfg.device = a.device;
  config::validate_all(cfg);
  set_threads(cfg.threads);
  video::RecorderOptions o;
  o.dir = a.out.empty() ? (fs::path(a.run) / "videos").string() : a.out;
  o.episodes = a.episodes;
  o.width = a.width;
  o.height = a.height;
  o.fps = a.fps;
  video::Recorder recorder(o);
  recorder.prepare(*envs::make_env(cfg.env));  // a machine that cannot render fails before the checkpoint loads
  auto agent = make_algorithm(cfg.algo, cfg, parse_device(cfg.device));
  agents::load_checkpoint(*agent, checkpoint_path(a.run));
  const uint64_t seed = a.seed ? *a.seed : evaluation_seed(cfg.seed);
  agents::EvalResult r;
  {
    const agents::ScopedEvaluationObserver watch(&recorder);
    r = agent->evaluate(a.episodes, seed);
  }
  out << fmt::format("{} {} iteration {} ({} env steps), evaluation seed {}:\n", cfg.algo, cfg.env.name,
                     agent->iteration(), agent->env_steps(), seed);
  for (const auto& e : recorder.recorded()) {
    out << fmt::format("  {}: return {:.2f}, {} steps, {} frames\n", e.path, e.episode_return, e.steps, e.frames);
  }
  out << fmt::format("return {:.2f} ± {:.2f} over {} episodes\n", r.mean, r.std, a.episodes);
  return 0;
}

}  // namespace

void add_render_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<RenderArgs>();
  auto* cmd = app.add_subcommand(
      "render", "Film the deterministic policy of a run's latest checkpoint: one MP4 (H.264) per episode, "
                "named as Gymnasium's RecordVideo names them");
  cmd->add_option("--run", args->run, "Run directory")->required();
  cmd->add_option("--episodes", args->episodes, "Episodes to film")->check(CLI::Range(1, 10000));
  cmd->add_option("--seed", args->seed, "Seed of the evaluation environment (default: the run's own evaluation "
                  "seed, the start states of its training-loop evaluations)");
  cmd->add_option("--out", args->out, "Directory of the videos (default RUN/videos)");
  cmd->add_option("--width", args->width, "Frame width in pixels, even (default: Gymnasium's: 480 for the MuJoCo "
                  "tasks, 500 for pendulum, 600 for cartpole_continuous)")
      ->check(CLI::Range(16, 4096));
  cmd->add_option("--height", args->height, "Frame height in pixels, even (default: Gymnasium's: 480, 500, 400)")
      ->check(CLI::Range(16, 4096));
  cmd->add_option("--fps", args->fps, "Frames per second (default: the environment's, 1 / dt)")
      ->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--device", args->device, "auto | cpu | cuda[:N]");
  cmd->callback([args, &action] { action = [args](std::ostream& out) { return run_render(*args, out); }; });
}

}  // namespace cdm::experiments
