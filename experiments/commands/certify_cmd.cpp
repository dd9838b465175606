// `cdm certify`: the stability certificate of a run's latest checkpoint (experiments/certify.h).

#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "experiments/certify.h"
#include "experiments/commands/commands.h"

namespace cdm::experiments {
namespace {

struct CertifyArgs {
  std::string run;
  std::string device;
  CertifyOptions options;
};

int run_certify(const CertifyArgs& a, std::ostream& out) {
  const auto c = certify_run(a.run, a.options, a.device);
  out << c.table();
  out << fmt::format("wrote {}/certificate.json\n", a.run);
  return 0;
}

}  // namespace

void add_certify_command(CLI::App& app, Action& action) {
  auto args = std::make_shared<CertifyArgs>();
  auto* cmd = app.add_subcommand(
      "certify", "Measure the stability certificate of a run's latest checkpoint (one-step condition, decay, basin, "
                 "Theorem 2) into DIR/certificate.json");
  cmd->add_option("--run", args->run, "Run directory")->required();
  cmd->add_option("--samples", args->options.samples, "States of each one-step sample (replay buffer, box)")
      ->check(CLI::Range(int64_t{1}, int64_t{100000000}));
  cmd->add_option("--horizon", args->options.horizon, "Steps T of the decay measurements")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--basin-starts", args->options.basin_starts, "Start states per reset-width scale (x1, x2)")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--pairs", args->options.pairs, "Pairs of nearby true-environment trajectories")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--directions", args->options.directions, "Random displacements per state for the sampled worst case")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", args->options.seed, "Seed of every random draw of the certificate");
  cmd->add_option("--device", args->device, "auto | cpu | cuda[:N]");
  cmd->callback([args, &action] { action = [args](std::ostream& out) { return run_certify(*args, out); }; });
}

}  // namespace cdm::experiments
