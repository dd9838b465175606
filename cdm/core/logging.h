#pragma once
// Logging through spdlog: stderr, plus a log file for a run directory.

#include <memory>
#include <string>

namespace spdlog::sinks {
class sink;
}

namespace cdm {

// Sets up the default logger on stderr: `level` is one of trace, debug, info, warn, error, off.
void init_logging(const std::string& level = "info");

// A log file (a run directory's log.txt) that receives a copy of every message of the default
// logger for as long as it lives; lines are appended to what the file holds.
class LogFile {
 public:
  explicit LogFile(const std::string& file);
  ~LogFile();  // the logger stops writing to the file
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;

  // A line for the file alone, whatever the logger's level: what stderr shows in another form
  // (the progress of each iteration, the final evaluation, the error a run ended with).
  void info(const std::string& line);
  void error(const std::string& line);

 private:
  void write(int level, const std::string& line);
  std::shared_ptr<spdlog::sinks::sink> sink_;
};

}  // namespace cdm
