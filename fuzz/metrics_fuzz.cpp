// The metrics reader used on resume: a metrics file, kept through the iteration the first byte
// gives. What is kept starts with the header and holds only rows of iterations up to it.

#include <sstream>
#include <string>

#include "cdm/core/error.h"
#include "experiments/metrics_file.h"
#include "experiments/run.h"
#include "fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const int64_t iteration = data[0];
  const std::string header = cdm::experiments::kCommonMetricsColumns;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  try {
    const auto kept = cdm::experiments::keep_metrics_through(in, header, iteration, "metrics.csv");
    if (kept.text.empty()) return 0;
    FUZZ_CHECK(kept.text.rfind(header + "\n", 0) == 0);
    std::istringstream again(kept.text);
    std::string line;
    std::getline(again, line);
    while (std::getline(again, line)) {
      FUZZ_CHECK(!line.empty());
      FUZZ_CHECK(std::stoll(line.substr(0, line.find(','))) <= iteration);
    }
  } catch (const cdm::Error&) {
  }
  return 0;
}
