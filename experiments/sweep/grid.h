#pragma once
// A sweep's grid file and the runs it expands into.
//
//   description: what the experiment is            (optional)
//   base:      {key: value, ...}                    settings of every run
//   axes:      {key: [value, ...], ...}             the product of these lists
//   variants:  {name: {key: value, ...}, ...}       (optional) product with the axes; the name labels the run
//   when:      [{match: {key: value}, set: {key: value}}, ...]
//                                                   (optional) applied in order to each run whose settings
//                                                   equal every key of `match` (compared as text)
//   scales:    {name: {base, axes, variants, when}} (optional) `--scale name`: its base merged over base,
//                                                   its axes replace those of the same key, its variants
//                                                   (when given) replace the variants, its rules follow
//
// Keys are config keys in the dotted form `cdm train --set` takes (`algo`, `env.name`, `seed`,
// `steps` and every key of the run's algorithm), plus `preset`: the preset the run's config starts
// from. A run's settings are applied in the order base, axes, variant, rules; each run's config is
// resolved and validated when the grid is loaded, so an unknown key, a value out of range or an
// unknown algorithm is an error naming the run and the file.

#include <string>
#include <utility>
#include <vector>

#include "cdm/agents/run_config.h"
#include "experiments/algorithms.h"

namespace cdm::experiments::sweep {

// One run of a grid.
struct GridRun {
  // The run directory's name under the sweep's directory: environment, variant (or algorithm), the
  // other axes' `key=value`, `s<seed>`, joined by '-'.
  std::string name;
  std::string variant;  // "" when the grid has no variants
  // Every setting of the run, in application order (a later value of a key replaced the earlier).
  std::vector<std::pair<std::string, std::string>> settings;
  std::string preset;  // "" = the algorithm's default preset
  agents::RunConfig config = make_run_config("cdm");

  // The value of `key` in settings ("" when unset).
  std::string setting(const std::string& key) const;
  // The arguments after `cdm train` that start or resume this run in `dir` (always with --resume, so
  // the same command starts it, resumes it after an interruption, and extends it to more steps).
  std::vector<std::string> train_args(const std::string& dir) const;
};

struct Grid {
  std::string source;  // the file
  std::string description;
  std::string scale;   // "" = the top level
  std::vector<GridRun> runs;
};

// Parses a grid; `source` names it in messages. Throws ConfigError naming the problem.
Grid parse_grid(const std::string& yaml_text, const std::string& source, const std::string& scale = "");
// Reads and parses a grid file (missing or unreadable: InputError).
Grid load_grid(const std::string& path, const std::string& scale = "");

}  // namespace cdm::experiments::sweep
