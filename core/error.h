#pragma once
// Error types shared by every cohex library.

#include <stdexcept>
#include <string>

namespace cohex {

/// An error caused by the user's input (a file, a record, a flag, a config key).
///
/// The CLI catches it, prints `what()` on one line and exits with status 2 (kExitUserError).
/// The message names the file, record and field and says what was expected; it never carries a
/// stack trace. Anything else that escapes is a bug and exits with status 1.
class UserError : public std::runtime_error {
 public:
  explicit UserError(const std::string& message) : std::runtime_error(message) {}
};

/// Exit status for bad input (see UserError).
constexpr int kExitUserError = 2;

}  // namespace cohex
