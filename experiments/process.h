#pragma once
// Running other programs: shell quoting and output capture, and workers that stop with the process
// that started them.

#include <string>

namespace cdm::experiments {

// `s` as one POSIX shell word ('...' with embedded quotes escaped).
std::string shell_quote(const std::string& s);
// `s` as a shell word quoted only when it needs to be (for commands shown to the user).
std::string shell_word(const std::string& s);
// Runs `command` with /bin/sh; its stdout and stderr in `output`. Returns the exit status (127:
// command not found; -1: it could not be started or was killed by a signal).
int run_shell(const std::string& command, std::string& output);

// The environment variable through which `cdm sweep` gives its PID to the `cdm train` workers it
// starts.
constexpr const char* kStopWithParentVariable = "CDM_STOP_WITH_PARENT";
// When the variable names this process's parent: SIGTERM (a checkpoint after the current env step,
// then exit 3) is asked for when the parent dies, by any signal (Linux's PR_SET_PDEATHSIG), and
// raised at once when it has died already. Without the variable, nothing.
void stop_with_parent_if_asked();

}  // namespace cdm::experiments
