// `cdm report`: tables and figures from run directories.

#include <ostream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "experiments/commands/commands.h"
#include "experiments/report/report.h"

namespace cdm::experiments {
namespace {

int run_report(const report::ReportOptions& o, std::ostream& out) {
  const auto rep = report::write_report(o);
  out << fmt::format("report of {} runs in {} groups: {}/report.md\n", rep.runs.size(), rep.groups.size(), o.out_dir);
  if (!rep.skipped.empty()) {
    out << fmt::format("skipped {} run{} without a first evaluation yet:", rep.skipped.size(),
                       rep.skipped.size() == 1 ? "" : "s");
    for (const auto& d : rep.skipped) out << ' ' << d;
    out << '\n';
  }
  for (const auto& f : rep.figures) out << "figure: " << f << '\n';
  return 0;
}

}  // namespace

void add_report_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<report::ReportOptions>();
  auto* cmd = app.add_subcommand(
      "report", "Tables (mean, CI, Welch's t-test, rliable aggregates) and gnuplot figures from run directories");
  cmd->add_option("--runs", o->runs, "Run directories, or folders holding them (a sweep's directory)")
      ->required()
      ->expected(1, -1);
  cmd->add_option("--out", o->out_dir, "Directory of report.md, groups.csv and the PNGs")->required();
  cmd->add_option("--reference", o->reference, "Label of the method the others are compared with (default cdm)");
  cmd->add_option("--bootstrap", o->bootstrap_reps, "Bootstrap resamples of the aggregate intervals")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", o->seed, "Seed of the bootstrap");
  cmd->add_option("--random-episodes", o->random_episodes, "Episodes of the random policy that scores 0")
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--wall-time-at", o->wall_time_steps,
                  "Add a table of each method's wall time at this many env steps per environment, runs that "
                  "stopped earlier extrapolated at their last 1,000 steps' rate (Tables 3 and 9)")
      ->check(CLI::Range(int64_t{1}, int64_t{1000000000000}));
  cmd->add_flag("!--no-plots", o->plots, "Write the tables only (no gnuplot)");
  cmd->callback([o, &action] { action = [o](std::ostream& out) { return run_report(*o, out); }; });
}

}  // namespace cdm::experiments
