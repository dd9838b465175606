// The numeric CSV readers: an actions file of 1–8 columns (the first byte picks) and the
// comma-separated vectors of the command line. Every row read holds that many finite numbers.

#include <cmath>
#include <sstream>
#include <string>

#include "cdm/core/error.h"
#include "experiments/csv.h"
#include "fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t columns = 1 + data[0] % 8;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    std::istringstream in(text);
    const auto rows = cdm::experiments::read_numeric_csv(in, columns, "fuzz.csv");
    for (const auto& row : rows) {
      FUZZ_CHECK(row.size() == columns);
      for (double v : row) FUZZ_CHECK(std::isfinite(v));
    }
  } catch (const cdm::Error&) {
  }
  try {
    const auto values = cdm::experiments::parse_number_list(text.substr(0, text.find('\n')), "--obs-noise");
    for (double v : values) FUZZ_CHECK(std::isfinite(v));
  } catch (const cdm::Error&) {
  }
  return 0;
}
