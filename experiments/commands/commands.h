#pragma once
// Subcommands of the `cdm` program. Each adds itself to the app and sets the
// action to run when it is selected.

#include <functional>
#include <iosfwd>

namespace CLI {
class App;
}

namespace cdm::experiments {

// What a subcommand runs once parsing succeeded; returns the exit status.
using Action = std::function<int(std::ostream& out)>;

void add_envs_command(CLI::App& app, Action& action);
void add_rollout_command(CLI::App& app, Action& action);
void add_train_command(CLI::App& app, Action& action);
void add_eval_command(CLI::App& app, Action& action);
void add_render_command(CLI::App& app, Action& action);
void add_certify_command(CLI::App& app, Action& action);
void add_config_command(CLI::App& app, Action& action);
void add_algos_command(CLI::App& app, Action& action);
void add_bench_report_command(CLI::App& app, Action& action);
void add_sweep_command(CLI::App& app, Action& action);
void add_report_command(CLI::App& app, Action& action);

}  // namespace cdm::experiments
