#pragma once
// Running other programs through the shell: quoting and output capture.

#include <string>

namespace cdm::experiments {

// `s` as one POSIX shell word ('...' with embedded quotes escaped).
std::string shell_quote(const std::string& s);
// `s` as a shell word quoted only when it needs to be (for commands shown to the user).
std::string shell_word(const std::string& s);
// Runs `command` with /bin/sh; its stdout and stderr in `output`. Returns the exit status (127:
// command not found; -1: it could not be started or was killed by a signal).
int run_shell(const std::string& command, std::string& output);

}  // namespace cdm::experiments
