#include "core/interrupt.h"

#include <signal.h>

#include <atomic>
#include <csignal>

namespace cohex {

namespace {

volatile std::sig_atomic_t g_pending = 0;
std::atomic<int> g_depth{0};
struct sigaction g_previous_int;
struct sigaction g_previous_term;

constexpr int kMaxGroups = kMaxInterruptGroups;
// Read by the handler, so plain sig_atomic_t slots (0 = free) rather than a container.
volatile std::sig_atomic_t g_groups[kMaxGroups] = {};

extern "C" void on_interrupt(int sig) {
  if (g_pending != 0) {
    // Second signal: no more waiting for a safe point, here or in the jobs.
    for (int i = 0; i < kMaxGroups; ++i) {
      const pid_t group = static_cast<pid_t>(g_groups[i]);
      if (group > 0) ::kill(-group, sig);
    }
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    return;
  }
  g_pending = sig;
}

}  // namespace

InterruptScope::InterruptScope() {
  if (g_depth.fetch_add(1) != 0) return;
  g_pending = 0;
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // reads and writes in progress carry on
  ::sigaction(SIGINT, &action, &g_previous_int);
  ::sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptScope::~InterruptScope() {
  if (g_depth.fetch_sub(1) != 1) return;
  ::sigaction(SIGINT, &g_previous_int, nullptr);
  ::sigaction(SIGTERM, &g_previous_term, nullptr);
}

int pending_interrupt() { return static_cast<int>(g_pending); }

bool add_interrupt_group(int pgid) {
  if (pgid <= 0) return false;
  for (int i = 0; i < kMaxGroups; ++i) {
    if (g_groups[i] == 0) {
      g_groups[i] = pgid;
      return true;
    }
  }
  return false;
}

void remove_interrupt_group(int pgid) {
  for (int i = 0; i < kMaxGroups; ++i) {
    if (g_groups[i] == pgid) g_groups[i] = 0;
  }
}

std::string signal_name(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(signal);
}

}  // namespace cohex
