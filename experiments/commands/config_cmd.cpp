// `cdm config`: print the resolved training config or the table of every config key.

#include <ostream>

#include <CLI/CLI.hpp>

#include "cdm/agents/train_config.h"
#include "experiments/commands/commands.h"
#include "experiments/presets.h"

namespace cdm::experiments {
namespace {

struct ConfigArgs {
  std::string env = "pendulum";
  std::string preset = "efficient";
  std::vector<std::string> sets;
  bool markdown = false;
};

}  // namespace

void add_config_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<ConfigArgs>();
  auto* cmd = app.add_subcommand("config", "Print the resolved training config (YAML) or, with --markdown, "
                                           "the table of every config key with default, range and meaning");
  cmd->add_option("--env", args->env, "Environment whose preset files apply");
  cmd->add_option("--preset", args->preset, "efficient (default) or paper");
  cmd->add_option("--set", args->sets, "Config override key=value (repeatable)");
  cmd->add_flag("--markdown", args->markdown, "Print the key table of the built-in defaults");
  cmd->callback([args, &action] {
    action = [args](std::ostream& out) {
      agents::TrainConfig cfg;
      if (args->markdown) {
        out << config::markdown_table(cfg);
        return 0;
      }
      cfg.env.name = args->env;
      apply_preset(cfg, args->preset, args->env);
      for (const auto& s : args->sets) config::apply_override(cfg, s);
      config::validate_all(cfg);
      out << config::to_yaml(cfg);
      return 0;
    };
  });
}

}  // namespace cdm::experiments
