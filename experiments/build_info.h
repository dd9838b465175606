#pragma once
// What this build of CDM was made from, for run summaries and reports.

#include <string>

namespace cdm::experiments {

struct BuildInfo {
  std::string commit;      // the source's git commit ("unknown" outside a repository)
  bool modified = false;   // whether tracked files had local changes when it was built
  std::string build_type;  // CMake's build type (Release, Debug, ...)
};

// Written at build time by cmake/CdmBuildInfo.cmake.
BuildInfo build_info();

}  // namespace cdm::experiments
