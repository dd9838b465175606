#pragma once
// Number formats shared by the report's tables.

#include <cmath>
#include <string>

#include <fmt/format.h>

namespace cdm::experiments::report {

// A p-value: three decimals, or scientific below 0.001; "—" for no test.
inline std::string fmt_p(double p) {
  if (!std::isfinite(p)) return "—";
  return p < 0.001 ? fmt::format("{:.1e}", p) : fmt::format("{:.3f}", p);
}

// A duration in seconds: s below 2 minutes, min below 2 hours, else h; "—" for none.
inline std::string fmt_duration(double s) {
  if (!std::isfinite(s)) return "—";
  if (s < 120) return fmt::format("{:.0f} s", s);
  if (s < 7200) return fmt::format("{:.1f} min", s / 60);
  return fmt::format("{:.2f} h", s / 3600);
}

// A CSV cell: the shortest exact form, empty for NaN.
inline std::string csv_number(double x) { return std::isfinite(x) ? fmt::format("{}", x) : ""; }

}  // namespace cdm::experiments::report
