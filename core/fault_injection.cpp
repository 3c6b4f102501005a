#include "core/fault_injection.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include "core/error.h"

namespace cohex {
namespace {

struct FaultPlan {
  bool active = false;  // COHEX_FAULT_INJECT is set
  long target = 0;      // the operation that fails (1-based); 0: list every operation
  int error = ENOSPC;   // what it fails with
  bool kill = false;    // instead of failing, the process is killed there (SIGKILL)
  long seen = 0;        // operations so far
};

FaultPlan parse_plan() {
  FaultPlan plan;
  const char* env = std::getenv("COHEX_FAULT_INJECT");
  if (env == nullptr || *env == '\0') return plan;
  const std::string value = env;
  const std::string expected =
      "COHEX_FAULT_INJECT: expected <n>[:ENOSPC|:EIO|:KILL] with n >= 0, got \"" + value + "\"";
  const size_t colon = value.find(':');
  const std::string count = value.substr(0, colon);
  if (count.empty() || count.size() > 9 || count.find_first_not_of("0123456789") != count.npos) {
    throw UserError(expected);
  }
  plan.target = std::stol(count);
  if (colon != std::string::npos) {
    const std::string name = value.substr(colon + 1);
    if (name == "ENOSPC") {
      plan.error = ENOSPC;
    } else if (name == "EIO") {
      plan.error = EIO;
    } else if (name == "KILL") {
      plan.kill = true;
    } else {
      throw UserError(expected);
    }
  }
  plan.active = true;
  return plan;
}

std::mutex& plan_mutex() {
  static std::mutex mutex;
  return mutex;
}

FaultPlan& the_plan() {
  static FaultPlan plan = parse_plan();  // thread-safe initialisation; parsed once
  return plan;
}

}  // namespace

void reload_fault_injection() {
  FaultPlan fresh = parse_plan();
  std::lock_guard<std::mutex> lock(plan_mutex());
  the_plan() = fresh;
}

int injected_fault(const char* op, const std::string& path) {
  FaultPlan& plan = the_plan();
  if (!plan.active) return 0;
  std::lock_guard<std::mutex> lock(plan_mutex());
  ++plan.seen;
  if (plan.target == 0) {
    std::fprintf(stderr, "cohex: fault point %ld: %s %s\n", plan.seen, op, path.c_str());
    return 0;
  }
  if (plan.seen != plan.target) return 0;
  if (plan.kill) {
    // A crash or a preemption in the middle of writing: nothing runs after it, no destructor,
    // no clean-up (scripts/chaos_train.sh).
    std::fprintf(stderr, "cohex: killed at point %ld: %s %s\n", plan.seen, op, path.c_str());
    std::fflush(stderr);
    ::kill(::getpid(), SIGKILL);
  }
  std::fprintf(stderr, "cohex: fault injected at point %ld: %s %s (%s)\n", plan.seen, op,
               path.c_str(), std::strerror(plan.error));
  return plan.error;
}

}  // namespace cohex
