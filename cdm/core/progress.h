#pragma once
// Progress display on stderr: a redrawn bar on a terminal, periodic plain
// lines otherwise (logs, CI).

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace cdm {

class Progress {
 public:
  // `total` units of work (e.g. env steps); `label` prefixes every line.
  // `interval_s` is the period of plain lines when not on a terminal.
  Progress(int64_t total, std::string label, std::FILE* out = stderr, double interval_s = 10.0);
  ~Progress();

  // Reports `done` units and a free-form status (e.g. "return -180.3").
  void update(int64_t done, const std::string& status = "");
  // Draws the final state and ends the line.
  void finish(const std::string& status = "");

  // Elapsed seconds since construction.
  double elapsed() const;
  // Whether output goes to a terminal.
  bool is_tty() const { return tty_; }

 private:
  std::string line(int64_t done, const std::string& status) const;

  int64_t total_;
  int64_t start_done_ = -1;
  std::string label_;
  std::FILE* out_;
  double interval_s_;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_print_;
  bool printed_ = false;
};

// Formats seconds as h:mm:ss or m:ss.
std::string format_duration(double seconds);

}  // namespace cdm
