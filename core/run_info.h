#pragma once
// Provenance of a run: which code, which settings, which seed.

#include <string>

#include "core/json_fields.h"

namespace cohex {

/// The git commit the binary was built from ("unknown" outside a git checkout).
const char* git_commit();

/// The cohex version string, e.g. "0.1.0".
const char* version();

/// Writes `dir/run_info.json` atomically: {"cohex_version", "git_commit", "command", "seed",
/// "config", "started_at"}. Every command that writes outputs calls it, so a result can always be
/// traced to the code and settings that made it.
void write_run_info(const std::string& dir,
                    const std::string& command,
                    const Json& resolved_config,
                    long long seed);

}  // namespace cohex
