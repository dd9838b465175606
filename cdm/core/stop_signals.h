#pragma once
// SIGINT and SIGTERM as requests to stop at the next safe point (a checkpoint): while a StopSignals
// lives, either signal is recorded instead of ending the process, and the training code asks
// caught() after each env step. One at a time per process; the request ends with it.

namespace cdm {

class StopSignals {
 public:
  // With `exit_on_second_interrupt`, a SIGINT after a caught signal writes `message` (static
  // storage) to stderr and ends the process at once with `exit_status`.
  explicit StopSignals(bool exit_on_second_interrupt = false, int exit_status = 1, const char* message = "");
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  // The signal caught while the current StopSignals lives (0: none yet, or none lives).
  static int caught();
  // Records `signal` as if it had arrived (for callers that stop a run themselves); ignored while
  // no StopSignals lives.
  static void request(int signal);
};

}  // namespace cdm
