#include "cli/stop_signals.h"

#include <signal.h>
#include <string.h>
#include <unistd.h>

#include <algorithm>

namespace vge::cli {

namespace {

// Long enough for the slowest stretch between safe points we know of (a DPT chunk of the
// 1B model at 518 px on lavapipe), short enough that a user is not left waiting on a hang.
constexpr unsigned kGraceSeconds = 60;

volatile sig_atomic_t g_signal = 0;
char g_notice[160];
size_t g_notice_len = 0;

void die_by(int signal) {
  ::signal(signal, SIG_DFL);
  ::raise(signal);  // delivered when the handler returns: the default action, termination
}

void on_grace_expired(int) {
  static const char msg[] = "\nno safe point reached in time: stopping at once\n";
  (void)!::write(2, msg, sizeof msg - 1);
  die_by(g_signal ? int(g_signal) : SIGINT);
}

// Only async-signal-safe calls: an atomic store, write(2), alarm(2), signal(2), raise(3).
void on_stop_signal(int signal) {
  if (stop_requested()) {
    die_by(signal);
    return;
  }
  g_signal = signal;
  request_stop(signal);
  (void)!::write(2, g_notice, g_notice_len);
  ::signal(SIGALRM, on_grace_expired);
  ::alarm(kGraceSeconds);
}

}  // namespace

void install_stop_signals(const char* program) {
  const std::string notice =
      std::string("\n") + program + ": stopping at the next safe point (press Ctrl-C again to stop at once)\n";
  g_notice_len = std::min(notice.size(), sizeof g_notice);
  memcpy(g_notice, notice.data(), g_notice_len);
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // file writes and waits go on; the run stops at its safe point
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int exit_code_for(const Interrupted& e) { return 128 + (e.signal() > 0 ? e.signal() : SIGINT); }

std::string interrupted_message(const char* program, const Interrupted& e) {
  const int s = e.signal() > 0 ? e.signal() : SIGINT;
  const std::string name = s == SIGINT ? "SIGINT" : s == SIGTERM ? "SIGTERM" : "signal " + std::to_string(s);
  return std::string(program) + ": interrupted by " + name +
         (e.where().empty() ? "" : " during " + e.where()) +
         ": stopped; this run's partial outputs were removed and files that existed before were left as they were";
}

}  // namespace vge::cli
