#pragma once
// A run's metrics.csv: read whole (for reports), or cut back on resume to the rows its checkpoint
// covers (later ones were written after the checkpoint by a process that was then killed).

#include <cstdint>
#include <istream>
#include <limits>
#include <string>
#include <vector>

namespace cdm::experiments {

// What the kept part of a metrics file holds.
struct KeptMetrics {
  std::string text;                                               // header and kept rows, '\n'-ended
  double wall_s = 0.0;                                            // wall time of the last kept row
  double best_return = -std::numeric_limits<double>::infinity();  // best evaluation return kept
};

// Reads a metrics file from `in`: its first line must be `header`; keeps it and the rows of
// iterations ≤ `iteration`, drops blank lines and a last line cut off before its newline. A row whose iteration is not an integer, whose wall
// time is not a finite number or whose evaluation return is neither empty nor a number throws
// cdm::InputError naming `source` and the line; so does a header that differs.
KeptMetrics keep_metrics_through(std::istream& in, const std::string& header, int64_t iteration,
                                 const std::string& source);

// A metrics file as numbers: one row per evaluation, NaN where a field is empty (a value that was
// not finite, or a column the algorithm had no value for at that iteration).
struct Metrics {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;  // each of columns.size() values

  // Index of `name` in columns, or -1.
  int column_index(const std::string& name) const;
  // The values of column `name` (empty when there is no such column).
  std::vector<double> column(const std::string& name) const;
};

// Reads a metrics file (header line, then rows of numbers or empty fields). A last line cut off
// before its newline (a run still writing, or killed) is left out; a row with another number of
// fields or a field that is not a number throws cdm::InputError naming `source` and the line.
Metrics read_metrics(std::istream& in, const std::string& source);
// The comma-separated fields of one metrics.csv line (a trailing comma ends with an empty field).
std::vector<std::string> split_fields(const std::string& line);
// Same from a file; an unreadable file is an InputError.
Metrics read_metrics_file(const std::string& path);

}  // namespace cdm::experiments
