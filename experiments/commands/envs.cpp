// `cdm envs`: the registered environments and their dimensions.

#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "envs/registry.h"
#include "experiments/commands/commands.h"

namespace cdm::experiments {
namespace {

std::string bounds(const std::vector<double>& lo, const std::vector<double>& hi) {
  bool uniform = true;
  for (size_t i = 1; i < lo.size(); ++i) uniform = uniform && lo[i] == lo[0] && hi[i] == hi[0];
  if (uniform && !lo.empty()) return fmt::format("[{}, {}]", lo[0], hi[0]);
  std::string s;
  for (size_t i = 0; i < lo.size(); ++i) s += fmt::format("{}[{}, {}]", i ? " " : "", lo[i], hi[i]);
  return s;
}

}  // namespace

void add_envs_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("envs", "List the registered environments with their dimensions");
  cmd->callback([&action]() {
    action = [](std::ostream& out) {
      out << fmt::format("{:<22} {:>7} {:>7} {:>9} {:>8}  {}\n", "name", "obs_dim", "act_dim", "state_dim",
                         "episode", "action bounds");
      for (const auto& entry : envs::registry()) {
        const auto env = envs::make_env(entry.name);
        const auto& s = env->spec();
        out << fmt::format("{:<22} {:>7} {:>7} {:>9} {:>8}  {}\n", s.name, s.obs_dim, s.act_dim, s.state_dim,
                           s.max_episode_steps, bounds(s.act_low, s.act_high));
      }
      return 0;
    };
  });
}

}  // namespace cdm::experiments
