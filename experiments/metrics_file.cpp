#include "experiments/metrics_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::experiments {
namespace {

// The whole of `field` as a T, or false.
template <class T>
bool parse_whole(const std::string& field, T& out) {
  const char* end = field.data() + field.size();
  const auto r = std::from_chars(field.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && !field.empty();
}

}  // namespace

KeptMetrics keep_metrics_through(std::istream& in, const std::string& header, int64_t iteration,
                                 const std::string& source) {
  KeptMetrics kept;
  std::string line;
  if (!std::getline(in, line)) return kept;
  if (line != header) {
    throw InputError(
        fmt::format("'{}' is not the metrics file of this run: its header is '{}', expected '{}'", source, line, header));
  }
  kept.text = line + '\n';
  for (int64_t number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    // A last line without its newline is a row whose write was cut off (the process was killed):
    // its checkpoint was never written, so it is dropped like any later row.
    if (in.eof()) break;
    std::stringstream ss(line);
    std::string it, steps, wall, ret;
    std::getline(ss, it, ',');
    std::getline(ss, steps, ',');
    std::getline(ss, wall, ',');
    std::getline(ss, ret, ',');
    int64_t row_iteration = 0;
    double row_wall = 0.0, row_return = 0.0;
    if (!parse_whole(it, row_iteration) || !parse_whole(wall, row_wall) || !std::isfinite(row_wall) ||
        (!ret.empty() && !parse_whole(ret, row_return))) {
      throw InputError(fmt::format("'{}' line {}: malformed row '{}'", source, number, line));
    }
    if (row_iteration > iteration) continue;
    kept.wall_s = row_wall;
    if (!ret.empty()) kept.best_return = std::max(kept.best_return, row_return);
    kept.text += line + '\n';
  }
  return kept;
}

}  // namespace cdm::experiments
