#include "cdm/agents/run_config.h"

#include <fmt/format.h>

namespace cdm::agents {

void EvalConfig::visit(config::Visitor& v) {
  v.field("every", every, "iterations between evaluations (the last iteration is always evaluated)",
          config::closed(1, 1000000));
  v.field("episodes", episodes, "episodes of the deterministic policy per evaluation", config::closed(1, 100000));
  v.field("checkpoint_every", checkpoint_every, "evaluations between checkpoints (and one at the end)",
          config::closed(1, 1000000));
  v.field("video_every", video_every,
          "every this many evaluations, the first episode is filmed into DIR/videos/rl-video-step-<env steps>.mp4 "
          "(0: none; as `cdm render` films)",
          config::closed(0, 1000000));
}

void LogConfig::visit(config::Visitor& v) {
  v.field("tensorboard", tensorboard,
          "TensorBoard event files in DIR/tb/: every metrics.csv column at its env step, the config as text");
}

RunConfig::RunConfig(std::string algo_name, std::unique_ptr<AlgorithmSettings> settings, std::vector<std::string> known)
    : algo(std::move(algo_name)), settings_of_(algo), settings_(std::move(settings)), known_(std::move(known)) {
  if (!settings_) throw Error("RunConfig: no settings for algorithm '" + algo + "'");
}

RunConfig::RunConfig(const RunConfig& o)
    : config::Section(o),
      algo(o.algo),
      steps(o.steps),
      seed(o.seed),
      device(o.device),
      threads(o.threads),
      env(o.env),
      eval(o.eval),
      log(o.log),
      settings_of_(o.settings_of_),
      settings_(o.settings_->clone()),
      known_(o.known_) {}

RunConfig& RunConfig::operator=(const RunConfig& o) {
  if (this != &o) *this = RunConfig(o);
  return *this;
}

void RunConfig::visit(config::Visitor& v) {
  visit_common(v);
  settings_->visit(v);
}

void RunConfig::visit_common(config::Visitor& v) {
  v.field("algo", algo, "algorithm; it decides which further sections exist (`cdm config --algo NAME`)", known_);
  v.field("steps", steps, "env steps of the run, warm-up included", config::at_least(1));
  v.field("seed", seed, "seed of every random source", config::at_least(0));
  v.field("device", device, "auto | cpu | cuda[:N]", {});
  v.field("threads", threads, "LibTorch intra-op threads", config::closed(1, 256));
  v.section("env", env, "environment");
  v.section("eval", eval, "evaluation and checkpoints");
  v.section("log", log, "what a run writes beside metrics.csv");
}

void RunConfig::validate() const {
  if (algo != settings_of_) {
    throw ConfigError(fmt::format("config key 'algo' is '{}' but this config holds the settings of '{}': the "
                                  "algorithm is chosen before the config is read (--algo, or the config file's "
                                  "top-level 'algo')",
                                  algo, settings_of_));
  }
  settings_->validate();
}

}  // namespace cdm::agents
