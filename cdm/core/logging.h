#pragma once
// Logging through spdlog: stderr, plus a log file for a run directory.

#include <string>

namespace cdm {

// Sets up the default logger: `level` is one of trace, debug, info, warn,
// error, off; `file` (optional) receives a copy of every message.
void init_logging(const std::string& level = "info", const std::string& file = "");

// Adds a log file to the running logger (e.g. once a run directory exists).
void add_log_file(const std::string& file);

}  // namespace cdm
