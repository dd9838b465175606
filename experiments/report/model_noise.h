#pragma once
// The report's table of performance kept under model noise (the paper's Section 7.6 and Table 8):
// for each group trained with `model.noise` = s > 0 and a group of the same settings trained
// without it, per seed kept = (R_noise − R_random) / (R_clean − R_random) of the final returns,
// and each method's kept fraction against the reference's at the same noise, paired by seed.

#include <functional>
#include <string>
#include <vector>

#include "experiments/report/report.h"

namespace cdm::experiments::report {

struct ModelNoiseTable {
  std::string markdown;  // "" when no group of the environment has a clean twin
  std::string csv_rows;  // rows of model_noise.csv (kModelNoiseCsvHeader's columns)
};

inline constexpr const char* kModelNoiseCsvHeader =
    "env,label,model_noise,pairs,clean_mean,noisy_mean,kept_mean,kept_ci_low,kept_ci_high,difference_mean,"
    "difference_ci_low,difference_ci_high,paired_p,paired_p_holm,detectable\n";

// `random` is the environment's random-policy return; `name` gives a group's name in the table.
// Holm–Bonferroni over the table's comparisons with the reference.
ModelNoiseTable model_noise_table(const std::vector<Group>& groups, const std::string& env, double random,
                                  const std::string& reference,
                                  const std::function<std::string(const Group&)>& name);

}  // namespace cdm::experiments::report
