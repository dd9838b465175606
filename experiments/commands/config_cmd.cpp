// `cdm config`: print the resolved training config of an algorithm, or the tables of every config
// key, and `cdm algos`: the registered algorithms.

#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "experiments/algorithms.h"
#include "experiments/commands/commands.h"
#include "experiments/presets.h"
#include "experiments/run.h"

namespace cdm::experiments {
namespace {

struct ConfigArgs {
  std::string algo;
  std::string env = "pendulum";
  std::string preset;
  std::string config_file;
  std::vector<std::string> sets;
  bool markdown = false;
};

// The keys every run has, then for each algorithm the keys of its own sections (defaults without
// a preset).
std::string key_tables() {
  struct CommonKeys : config::Section {
    agents::RunConfig run = make_run_config("cdm");
    void visit(config::Visitor& v) override { run.visit_common(v); }
  } common;
  std::string out = "Every run:\n\n" + config::markdown_table(common) + "\n";
  for (const auto& name : algorithm_names()) {
    auto cfg = make_run_config(name);
    out += fmt::format("`--algo {}` ({}):\n\n", name, find_algorithm(name).description);
    out += config::markdown_table(cfg.algorithm_settings()) + "\n";
  }
  return out;
}

}  // namespace

void add_config_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<ConfigArgs>();
  auto* cmd = app.add_subcommand("config", "Print the resolved training config (YAML) of an algorithm or, with "
                                           "--markdown, the tables of every config key with default, range and "
                                           "meaning");
  cmd->add_option("--algo", args->algo, "Algorithm whose config is printed (default cdm; see `cdm algos`)");
  cmd->add_option("--env", args->env, "Environment whose preset files apply");
  cmd->add_option("--preset", args->preset, "efficient (default) or paper");
  cmd->add_option("--config", args->config_file, "YAML config file applied after the preset");
  cmd->add_option("--set", args->sets, "Config override key=value (repeatable)");
  cmd->add_flag("--markdown", args->markdown, "Print the key tables of the built-in defaults");
  cmd->callback([args, &action] {
    action = [args](std::ostream& out) {
      if (args->markdown) {
        out << key_tables();
        return 0;
      }
      auto cfg = resolve_config({args->algo, args->env, args->preset, args->config_file, args->sets});
      config::validate_all(cfg);
      out << config::to_yaml(cfg);
      return 0;
    };
  });
}

void add_algos_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("algos", "List the registered algorithms with their presets");
  cmd->callback([&action] {
    action = [](std::ostream& out) {
      for (const auto& e : algorithms()) {
        const auto presets = preset_names(e.name);
        out << fmt::format("{:<12} {} (presets: {})\n", e.name, e.description,
                           presets.empty() ? std::string("none") : fmt::format("{}", fmt::join(presets, ", ")));
      }
      return 0;
    };
  });
}

}  // namespace cdm::experiments
