#pragma once
// The report's wall-time table (the paper's Tables 3 and 9): each method's wall time per environment
// at a common number of env steps, and the reference's wall time over each other method's, per
// environment and as a geometric mean over the environments with a t-interval.
//
// A run's wall time at N env steps is read from its metrics rows (env_steps, wall_s), interpolated
// linearly between the rows on either side of N (below the first row, from 0 s at 0 steps). A run
// that stopped before N is extrapolated at the rate of its last kWallRateWindow env steps:
// wall(last) + rate · (N − last). Where the cost of a step grows with the data (MBPO's model fits
// and replay buffer do), that extrapolation is a lower bound; the table marks such cells.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "experiments/report/report.h"

namespace cdm::experiments::report {

inline constexpr int64_t kWallRateWindow = 1000;

struct WallProjection {
  double wall_s = NAN;        // NaN: the run has no metrics row with a positive env step count
  bool extrapolated = false;  // the run stopped before the asked env steps
  double rate_s = NAN;        // seconds per env step over the last kWallRateWindow steps (NaN: one row)
};

// The run's wall time at `steps` (> 0) env steps.
WallProjection project_wall_time(const RunData& run, int64_t steps);

struct WallTimeTable {
  std::string markdown;  // "" when no group has a wall time
  std::string csv_rows;  // rows of wall_time.csv (kWallTimeCsvHeader's columns)
};

inline constexpr const char* kWallTimeCsvHeader = "env,label,runs,extrapolated,env_steps,wall_s,rate_s_per_step\n";

// The table over every environment of `groups` at `steps` env steps; `name` gives a group's name.
WallTimeTable wall_time_table(const std::vector<Group>& groups, int64_t steps, const std::string& reference,
                              const std::function<std::string(const Group&)>& name);

}  // namespace cdm::experiments::report
