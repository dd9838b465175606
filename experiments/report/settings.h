#pragma once
// The settings of a run as `cdm report` compares them: every config key and value but those that
// do not change what is learnt (seed, device, threads, log.*, eval.video_every).

#include <string>
#include <utility>
#include <vector>

#include "cdm/agents/run_config.h"

namespace cdm::experiments::report {

using KeyValues = std::vector<std::pair<std::string, std::string>>;

KeyValues setting_values(agents::RunConfig c);
// "key=value\n" of each, in order: one string that two runs share when their settings are equal.
std::string joined(const KeyValues& kv);
// The value of `key` ("" when absent).
std::string value_of(const KeyValues& kv, const std::string& key);

}  // namespace cdm::experiments::report
