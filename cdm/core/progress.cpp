#include "cdm/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace cdm {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto s = static_cast<int64_t>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}:{:02d}:{:02d}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02d}", s / 60, s % 60);
}

Progress::Progress(int64_t total, std::string label, std::FILE* out, double interval_s)
    : total_(std::max<int64_t>(total, 1)),
      label_(std::move(label)),
      out_(out),
      interval_s_(interval_s),
      tty_(isatty(fileno(out)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_) {}

Progress::~Progress() {
  if (!finished_ && printed_ && tty_) std::fputc('\n', out_);
}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string Progress::line(int64_t done, const std::string& status) const {
  const double frac = std::clamp(static_cast<double>(done) / static_cast<double>(total_), 0.0, 1.0);
  const double el = elapsed();
  // Remaining time from the rate since the first report (resumed runs start late).
  const int64_t base = std::max<int64_t>(start_done_, 0);
  const double rate = done > base && el > 0 ? static_cast<double>(done - base) / el : 0.0;
  const double remaining = rate > 0 ? static_cast<double>(total_ - done) / rate : NAN;
  std::string bar;
  if (tty_) {
    const int width = 24;
    const int filled = static_cast<int>(frac * width);
    bar = "[" + std::string(filled, '#') + std::string(width - filled, '.') + "] ";
  }
  return fmt::format("{}: {}{}/{} ({:.0f}%) elapsed {} remaining {}{}{}", label_, bar, done, total_, 100 * frac,
                     format_duration(el), format_duration(remaining), status.empty() ? "" : "  ", status);
}

void Progress::update(int64_t done, const std::string& status) {
  if (start_done_ < 0) start_done_ = done;
  const auto now = std::chrono::steady_clock::now();
  if (tty_) {
    std::fprintf(out_, "\r\033[K%s", line(done, status).c_str());
    std::fflush(out_);
    printed_ = true;
    return;
  }
  if (!printed_ || std::chrono::duration<double>(now - last_print_).count() >= interval_s_) {
    std::fprintf(out_, "%s\n", line(done, status).c_str());
    std::fflush(out_);
    last_print_ = now;
    printed_ = true;
  }
}

void Progress::finish(const std::string& status) {
  if (finished_) return;
  finished_ = true;
  if (tty_) {
    std::fprintf(out_, "\r\033[K%s\n", line(total_, status).c_str());
  } else {
    std::fprintf(out_, "%s\n", line(total_, status).c_str());
  }
  std::fflush(out_);
}

}  // namespace cdm
