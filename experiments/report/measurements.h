#pragma once
// The report's table of what other commands measured on the runs' final checkpoints: the
// certificates of `cdm certify` and the evaluations of `cdm eval --record` (RunData::measurements),
// each method against the reference seed by seed.

#include <functional>
#include <string>
#include <vector>

#include "experiments/report/report.h"

namespace cdm::experiments::report {

struct MeasurementsTable {
  std::string markdown;  // "" when no run of the environment has a measurement
  std::string csv_rows;  // rows of measurements.csv (kMeasurementsCsvHeader's columns)
};

// In the table's units: fractions and their differences in % and points; ratios as geometric means
// and their differences (and the detectable difference) as factors.
inline constexpr const char* kMeasurementsCsvHeader =
    "env,measurement,label,runs,mean,ci_low,ci_high,pairs,difference_mean,difference_ci_low,difference_ci_high,"
    "paired_p,paired_p_holm,detectable\n";

// The table of `env`'s groups: per measurement and method, the mean over runs with its 95 %
// t-interval (ratios: geometric mean and interval), and against `reference` on the seeds both have
// the paired difference (ratios: the factor), its paired t-test with the Holm–Bonferroni adjustment
// over that method's comparisons in this table (one family per method), and the difference the test
// would detect. `name` gives a group's name in the table.
MeasurementsTable measurements_table(const std::vector<Group>& groups, const std::string& env,
                                     const std::string& reference,
                                     const std::function<std::string(const Group&)>& name);

}  // namespace cdm::experiments::report
