#pragma once
// The metrics file of a run on resume: the rows a checkpoint covers are kept, later ones (written
// after the checkpoint by a process that was then killed) are dropped.

#include <cstdint>
#include <istream>
#include <limits>
#include <string>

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

}  // namespace cdm::experiments
