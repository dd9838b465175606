#include "experiments/metrics_file.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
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

int Metrics::column_index(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
}

std::vector<double> Metrics::column(const std::string& name) const {
  std::vector<double> out;
  const int c = column_index(name);
  if (c < 0) return out;
  out.reserve(rows.size());
  for (const auto& r : rows) out.push_back(r[static_cast<size_t>(c)]);
  return out;
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::stringstream ss(line);
  while (std::getline(ss, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

Metrics read_metrics(std::istream& in, const std::string& source) {
  Metrics m;
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw InputError(fmt::format("'{}' has no header line", source));
  m.columns = split_fields(line);
  for (int64_t number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    if (in.eof()) break;  // cut off before its newline
    const auto fields = split_fields(line);
    if (fields.size() != m.columns.size()) {
      throw InputError(fmt::format("'{}' line {}: {} fields where the header has {}", source, number, fields.size(),
                                   m.columns.size()));
    }
    std::vector<double> row;
    row.reserve(fields.size());
    for (size_t i = 0; i < fields.size(); ++i) {
      double v = std::numeric_limits<double>::quiet_NaN();
      if (!fields[i].empty() && !parse_whole(fields[i], v)) {
        throw InputError(fmt::format("'{}' line {}: {} '{}' is not a number", source, number, m.columns[i], fields[i]));
      }
      row.push_back(v);
    }
    m.rows.push_back(std::move(row));
  }
  return m;
}

Metrics read_metrics_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("cannot read '{}'", path));
  return read_metrics(in, path);
}

}  // namespace cdm::experiments
