// Trains CDM and SAC on a task of one's own (point_mass.h) through the library API:
//
//   custom_env OUT_DIR [STEPS]
//
// registers the environment, makes each algorithm's config through the registry (its default
// preset, then a few overrides), trains it into OUT_DIR/<algo> and prints the final evaluation.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "cdm/core/config.h"
#include "envs/registry.h"
#include "experiments/algorithms.h"
#include "experiments/presets.h"
#include "experiments/run.h"
#include "point_mass.h"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: custom_env OUT_DIR [STEPS]\n");
    return 2;
  }
  const std::string out = argv[1];
  const long steps = argc > 2 ? std::stol(argv[2]) : 3000;
  try {
    cdm::envs::register_env({"point_mass", "a point mass pushed to the origin",
                             [](const cdm::envs::EnvOptions& o) { return std::make_unique<PointMass>(o); }});
    // Smaller networks and less model work than the presets: the task is small.
    const std::vector<std::string> common = {"schedule.warmup_steps=500", "eval.episodes=5", "sac.hidden_width=64"};
    const std::vector<std::string> cdm_only = {"model.hidden=64", "metric.hidden=32", "schedule.model_updates=50",
                                               "schedule.metric_updates=10", "schedule.rollout_batch=500"};
    for (const std::string algo : {"cdm", "sac"}) {
      auto config = cdm::experiments::make_run_config(algo);
      config.env.name = "point_mass";
      cdm::experiments::apply_preset(config, "", config.env.name);
      config.steps = steps;
      config.device = "cpu";
      for (const auto& s : common) cdm::config::apply_override(config, s);
      if (algo == "cdm")
        for (const auto& s : cdm_only) cdm::config::apply_override(config, s);
      cdm::config::validate_all(config);
      cdm::experiments::RunOptions options;
      options.out_dir = out + "/" + algo;
      options.progress = false;
      const auto r = cdm::experiments::train_run(config, options);
      std::printf("%s point_mass: final evaluation %.2f ± %.2f after %lld env steps (%.1f s)\n", algo.c_str(),
                  r.final_return, r.final_return_std, static_cast<long long>(r.env_steps), r.wall_s);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
