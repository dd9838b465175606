#include "experiments/report/settings.h"

#include "cdm/core/config.h"

namespace cdm::experiments::report {

KeyValues setting_values(agents::RunConfig c) {
  KeyValues out;
  for (auto& kv : config::values(c)) {
    if (kv.first == "seed" || kv.first == "device" || kv.first == "threads" || kv.first.rfind("log.", 0) == 0 ||
        kv.first == "eval.video_every") {
      continue;
    }
    out.push_back(std::move(kv));
  }
  return out;
}

std::string joined(const KeyValues& kv) {
  std::string s;
  for (const auto& x : kv) s += x.first + "=" + x.second + "\n";
  return s;
}

std::string value_of(const KeyValues& kv, const std::string& key) {
  for (const auto& x : kv) {
    if (x.first == key) return x.second;
  }
  return "";
}

}  // namespace cdm::experiments::report
