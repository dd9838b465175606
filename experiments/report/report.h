#pragma once
// `cdm report`: tables and figures from run directories (nothing is re-run).
//
// Runs are grouped by everything in their config but the seed (and the device and thread count):
// one group is one method on one environment. Its label is the algorithm, followed by the settings
// that tell it apart from the other groups of that algorithm and environment where they differ from
// the algorithm's preset (e.g. `cdm stability.beta_stab_init=0`).
//
//   OUT/report.md        per environment: final and best return (mean ± std, 95 % t-interval),
//                        Welch's p against the reference method, steps to the target, wall time;
//                        then rliable's aggregates of normalised scores (IQM and mean with
//                        stratified-bootstrap intervals, probability of improvement, performance
//                        profiles) and the figures
//   OUT/groups.csv       the per-environment table as numbers
//   OUT/wall_time.csv    with --wall-time-at N: each method's wall time at N env steps (wall_time.h)
//   OUT/*.png            learning curves, final returns with their intervals, stability, performance profiles
//                        (gnuplot; each with its .dat and .gp beside it)
// A single run gets its own figure instead: evaluation return with its std band, the losses,
// β_stab and the contraction-energy ratio (run.png).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "experiments/report/run_data.h"
#include "experiments/report/statistics.h"

namespace cdm::experiments::report {

struct ReportOptions {
  std::vector<std::string> runs;  // run directories or folders holding them
  std::string out_dir;
  std::string reference = "cdm";  // label of the method the others are tested against
  int bootstrap_reps = 2000;
  uint64_t seed = 0;              // of the bootstrap
  bool plots = true;
  std::string gnuplot = "gnuplot";
  int random_episodes = 20;       // episodes of the random policy that scores 0
  // > 0: a table of each method's wall time at this many env steps per environment, with the
  // reference's over each other method's (wall_time.h; Tables 3 and 9) and OUT/wall_time.csv.
  int64_t wall_time_steps = 0;
};

// One method on one environment.
struct Group {
  std::string env, algo, label;
  std::vector<const RunData*> runs;
  Summary final_return, best_return;
  // Against the reference method on the same environment (NaN: no reference, or this is it).
  // Runs are paired by seed: runs of one seed share their evaluation start states.
  double p_value = 0.0;           // Welch's t-test of the final returns
  double p_holm = 0.0;            // p_value, Holm–Bonferroni-adjusted over the report's comparisons
  size_t pairs = 0;               // seeds with a final return in both groups
  Summary difference;             // this method's final return − the reference's, per paired seed
  double paired_p = 0.0;          // paired t-test of those differences
  double paired_p_holm = 0.0;     // paired_p, Holm–Bonferroni-adjusted over the report's comparisons
  double detectable = 0.0;        // the difference the paired test detects with 80 % power at α = 0.05
  int reached = 0;                // runs that reached the environment's target
  double steps_to_target = 0.0;   // mean env steps to reach it over those runs (NaN: none did)
  // The reference's steps to the target − this method's, per seed where both reached it (n = 0: none).
  Summary steps_difference;
  double wall_s = 0.0;            // mean wall time per run
  int64_t steps_min = 0, steps_max = 0;  // env steps of the runs' last evaluations
  // Where the environment has a maximum return (CartPole's 200): the runs that reached it, the mean
  // fraction of their later evaluations within 2.5 % of it (CartPole: ≥ 195), and the mean deepest
  // drop below the maximum after it was first reached (NaN: no run reached it).
  int reached_max = 0;
  double held_fraction = 0.0;
  double deepest_drop = 0.0;
};

// What normalises an environment's returns and sets its target.
struct EnvScores {
  std::string env;
  double random = 0.0;
  bool has_reference = false;
  double reference = 0.0;
  std::string reference_source;
  std::string best_baseline;      // label of the best non-reference group by final mean ("" = none)
  double target = 0.0;            // 90 % of the way from random to the best baseline's final mean
};

struct Report {
  std::vector<RunData> runs;
  std::vector<std::string> skipped;  // run directories without a first evaluation yet (left out)
  std::vector<Group> groups;      // by environment, then label
  std::vector<EnvScores> envs;
  std::string markdown;
  std::vector<std::string> figures;  // PNG paths written
};

// A group's final returns by seed (the runs with a finite final return).
std::map<uint64_t, double> finals_by_seed(const Group& g);

// Reads the runs and computes every table; writes nothing.
Report build_report(const ReportOptions& options);
// Builds the report and writes report.md, groups.csv and (with options.plots) the figures.
Report write_report(const ReportOptions& options);

}  // namespace cdm::experiments::report
