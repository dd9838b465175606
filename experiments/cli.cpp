#include "experiments/cli.h"
#include "experiments/run.h"

#include <iostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cdm/core/error.h"
#include "cdm/core/logging.h"
#include "cdm/core/version.h"
#include "cdm/nn/gemm.h"
#include "cdm/nn/vector_path.h"
#include "experiments/commands/commands.h"
#include "experiments/version_info.h"

namespace cdm::experiments {

int cdm_main(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"cdm: Contraction Dynamics Model, provably stable model-based reinforcement learning"};
  app.name("cdm");
  app.require_subcommand(1);
  app.set_version_flag("--version", version_string());
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "Log level: trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));

  Action action;
  add_envs_command(app, action);
  add_rollout_command(app, action);
  add_train_command(app, action);
  add_eval_command(app, action);
  add_render_command(app, action);
  add_certify_command(app, action);
  add_config_command(app, action);
  add_algos_command(app, action);
  add_sweep_command(app, action);
  add_report_command(app, action);
  add_bench_report_command(app, action);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    out << app.help();
    return 0;
  } catch (const CLI::CallForVersion& e) {
    out << e.what() << '\n';
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e, out, err);
    err << "error: " << e.what() << '\n';
    err << "run with --help for usage\n";
    return e.get_exit_code() != 0 ? 2 : 0;
  } catch (const Error& e) {
    err << "error: " << e.what() << '\n';
    return 1;
  }

  try {
    nn::check_gemm_environment();
    nn::check_vector_environment();
    init_logging(log_level);
    return action ? action(out) : 0;
  } catch (const InterruptedError& e) {
    err << e.what() << '\n';
    return kExitInterrupted;
  } catch (const Error& e) {
    err << "error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << '\n';
    return 1;
  }
}

}  // namespace cdm::experiments
