#include "cdm/core/logging.h"

#include <algorithm>
#include <memory>

#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "cdm/core/error.h"

namespace cdm {

void init_logging(const std::string& level) {
  auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") {
    throw ConfigError(fmt::format("log level '{}': expected trace, debug, info, warn, error or off", level));
  }
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>("cdm", sink);
  logger->set_pattern("[%H:%M:%S.%e] [%^%l%$] %v");
  logger->set_level(lvl);
  spdlog::set_default_logger(logger);
}

LogFile::LogFile(const std::string& file) {
  try {
    sink_ = std::make_shared<spdlog::sinks::basic_file_sink_mt>(file, false);
  } catch (const spdlog::spdlog_ex& e) {
    throw Error(fmt::format("log file '{}' cannot be opened: {}", file, e.what()));
  }
  sink_->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
  spdlog::default_logger()->sinks().push_back(sink_);
  spdlog::default_logger()->flush_on(spdlog::level::info);
}

LogFile::~LogFile() {
  auto& sinks = spdlog::default_logger()->sinks();
  sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
}

void LogFile::info(const std::string& line) { write(spdlog::level::info, line); }
void LogFile::error(const std::string& line) { write(spdlog::level::err, line); }

void LogFile::write(int level, const std::string& line) {
  try {
    const spdlog::details::log_msg msg(spdlog::source_loc{}, "cdm", static_cast<spdlog::level::level_enum>(level),
                                       line);
    sink_->log(msg);
    sink_->flush();
  } catch (const spdlog::spdlog_ex&) {
    // A log line that cannot be written (a full disk) must not end the run: the checkpoint decides.
  }
}

}  // namespace cdm
