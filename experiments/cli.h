#pragma once
// The `cdm` program as a library function, so tests can run it in-process.

#include <iosfwd>

namespace cdm::experiments {

// Runs the `cdm` command line; returns the process exit status. Normal output
// goes to `out`, errors and help on bad usage to `err`.
int cdm_main(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace cdm::experiments
