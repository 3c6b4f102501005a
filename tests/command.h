#pragma once
// Running an arbitrary shell command from a test (run_cohex in tests/testing.h is built on it).

#include <string>

#include "tests/testing.h"

namespace cohex::testing {

/// Runs `command` with /bin/sh (stderr joined to stdout) and captures its output and status.
CommandResult run_command(const std::string& command);

}  // namespace cohex::testing
