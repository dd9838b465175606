#pragma once
// A run's metrics.csv without its wall-clock columns (wall_s, and the timings named *_ms or
// *_per_s): what an exact resume must reproduce.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace cdm::test {

inline bool is_timing_column(const std::string& name) {
  auto ends_with = [&](const std::string& s) {
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  return name == "wall_s" || ends_with("_ms") || ends_with("_per_s");
}

inline std::vector<std::string> metrics_without_timings(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::vector<std::string> out;
  std::vector<bool> timing;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) fields.push_back(x);
    if (line.size() > 0 && line.back() == ',') fields.emplace_back();
    if (timing.empty()) {
      for (const auto& f : fields) timing.push_back(is_timing_column(f));
    }
    std::string kept;
    for (size_t i = 0; i < fields.size(); ++i) {
      if (i < timing.size() && timing[i]) continue;
      kept += fields[i] + ",";
    }
    out.push_back(kept);
  }
  return out;
}

}  // namespace cdm::test
