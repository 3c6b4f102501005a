#pragma once
// A test seam that makes one file-system operation of cohex's output writers
// fail, as a full or failing disk would (SQLite's I/O-error testing injects a fault at every
// write in turn and checks that the database is never corrupt; tests/write_fault_* walks the
// same way over cohex's commands).
//
//   COHEX_FAULT_INJECT=<n>[:ENOSPC|:EIO]   the n-th operation (1-based) fails with that errno
//                                          (ENOSPC by default); it says so on stderr
//   COHEX_FAULT_INJECT=<n>:KILL            the process is killed (SIGKILL) just before the n-th
//                                          operation, as a crash or preemption would
//   COHEX_FAULT_INJECT=0                   nothing fails; every operation is listed on stderr
//
// Unset (the normal case), a call costs one test of a flag that was read once.

#include <string>

namespace cohex {

/// Called by an output writer just before one operation ("open", "write", "fsync", "rename",
/// "mkdir") on `path`. Returns 0 when the operation should go ahead, or the errno it must fail
/// with (the caller then behaves exactly as if the system call had returned that error).
/// Throws UserError when COHEX_FAULT_INJECT is set to something else than the forms above.
int injected_fault(const char* op, const std::string& path);

/// Reads COHEX_FAULT_INJECT again and restarts the count (for tests that set it in-process;
/// commands read it once, at their first operation).
void reload_fault_injection();

}  // namespace cohex
