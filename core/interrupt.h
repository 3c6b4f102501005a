#pragma once
// Interrupts at safe points: while an InterruptScope is alive, SIGINT and
// SIGTERM only set a flag, which long-running loops poll between steps (the trainer after each
// optimiser step) to stop where everything on disk is consistent, say what is there and how to
// go on, and exit 130 / 143 as a shell expects. A second signal while the first is pending
// kills the process at once (the default action), so a stuck run can still be stopped.

#include <stdexcept>
#include <string>

namespace cohex {

/// Thrown at a safe point after SIGINT or SIGTERM. main() prints what() and exits with
/// exit_code() (128 + the signal number: 130 for SIGINT, 143 for SIGTERM).
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& message)
      : std::runtime_error(message), signal_(signal) {}
  int signal() const { return signal_; }
  int exit_code() const { return 128 + signal_; }

 private:
  int signal_;
};

/// Installs the flag-setting handlers for its lifetime and restores the previous ones after.
/// Scopes nest (an experiment's training inside the experiment's scope).
class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};

/// The pending signal (SIGINT or SIGTERM), or 0 when none arrived.
int pending_interrupt();

/// How many process groups add_interrupt_group holds at once (fixed slots: the signal handler
/// reads them, so no container that could allocate).
constexpr int kMaxInterruptGroups = 64;

/// Process groups that a second signal is also passed on to before it kills this process: the
/// jobs of core/job_pool.h run in groups of their own, out of the terminal's reach, so without
/// this a second Ctrl-C would kill the parent and leave them running. At most
/// kMaxInterruptGroups at once; returns false (and registers nothing) beyond that.
bool add_interrupt_group(int pgid);
/// Forgets a group of add_interrupt_group (its job has exited).
void remove_interrupt_group(int pgid);

/// "SIGINT" / "SIGTERM" / "signal N".
std::string signal_name(int signal);

}  // namespace cohex
