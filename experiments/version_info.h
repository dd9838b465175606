#pragma once
// Versions of CDM and the libraries it runs on, for --version and summaries.

#include <string>

namespace cdm::experiments {

// "cdm X.Y.Z (LibTorch A.B.C, ...)".
std::string version_string();
// LibTorch version, e.g. "1.13.1".
std::string torch_version();

}  // namespace cdm::experiments
