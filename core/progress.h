#pragma once
// Progress reporting on stderr: a redrawn bar on a terminal, plain periodic lines otherwise
// (CI logs, pipes), so that long work is never silent.

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <utility>

namespace cohex {

/// A progress bar for `total` units of work named `label`.
///
/// On a terminal the line is redrawn at most 10 times a second; elsewhere a line is printed at
/// most every `plain_interval_s` seconds and at the end. `total` 0 means unknown.
class Progress {
 public:
  Progress(std::string label, long long total, double plain_interval_s = 10.0);
  ~Progress();

  /// Sets the number of units done and an optional status text (e.g. "loss 0.693").
  void update(long long done, const std::string& status = "");

  /// Prints the final line (idempotent; also called by the destructor).
  void finish(const std::string& status = "");

  /// Globally silences all progress output (for --quiet).
  static void set_quiet(bool quiet);
  /// Whether --quiet is in force.
  static bool quiet();

 private:
  void draw(bool final_line);

  std::string label_;
  long long total_;
  long long done_ = 0;
  std::string status_;
  double plain_interval_s_;
  bool tty_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

/// A status line on stderr (which stage a long command is in, where it wrote), silenced by
/// --quiet like the progress bars; errors, warnings and a command's result are not status.
template <typename... Args>
void status(fmt::format_string<Args...> format, Args&&... args) {
  if (Progress::quiet()) return;
  fmt::print(stderr, format, std::forward<Args>(args)...);
}

}  // namespace cohex
