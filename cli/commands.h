#pragma once
// One function per `cohex` subcommand. Each lives in its own cli/cmd_<name>.cpp, parses its
// flags into the library's option struct and calls the library; no logic lives in cli/.

#include <CLI/CLI.hpp>

namespace cohex::cli {

// Each add_* registers a subcommand on `app` with its --help text and a callback.

}  // namespace cohex::cli
