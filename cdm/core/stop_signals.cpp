#include "cdm/core/stop_signals.h"

#include <csignal>
#include <cstdlib>
#include <cstring>

#include <unistd.h>

namespace cdm {
namespace {

volatile std::sig_atomic_t g_caught = 0;
volatile std::sig_atomic_t g_active = 0;  // a StopSignals lives
volatile std::sig_atomic_t g_exit_on_second = 0;
int g_exit_status = 1;
const char* g_message = "";
struct sigaction g_old_int {}, g_old_term {};

extern "C" void on_stop_signal(int sig) {
  if (g_caught != 0 && sig == SIGINT && g_exit_on_second != 0) {
    const ssize_t ignored = ::write(2, g_message, std::strlen(g_message));
    (void)ignored;
    std::_Exit(g_exit_status);
  }
  g_caught = sig;
}

}  // namespace

StopSignals::StopSignals(bool exit_on_second_interrupt, int exit_status, const char* message) {
  g_caught = 0;
  g_active = 1;
  g_exit_on_second = exit_on_second_interrupt ? 1 : 0;
  g_exit_status = exit_status;
  g_message = message;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  g_active = 0;
  g_caught = 0;
}

int StopSignals::caught() { return g_caught; }

void StopSignals::request(int signal) {
  if (g_active != 0) g_caught = signal;
}

}  // namespace cdm
