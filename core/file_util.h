#pragma once
// Crash-safe file output and small filesystem helpers.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace cohex {

/// Reads a whole file; throws UserError naming the path when it cannot be read.
std::string read_file(const std::filesystem::path& path);

/// The lines of `text` without their line ends ("\n", or "\r\n"), in order; a text ending in
/// "\n" gives a last, empty line, so that line i (0-based) is line i + 1 of a file.
std::vector<std::string> split_lines(const std::string& text);

/// Writes `content` to `path` atomically: into a temporary sibling, flushed and fsync'ed, then
/// renamed over `path`. A crash leaves either the old file or the new one, never half of it.
/// Parent folders are created. Throws UserError when the folder cannot be written.
void write_file_atomic(const std::filesystem::path& path, const std::string& content);

/// Builds a folder atomically: `fill` writes into a fresh temporary sibling of `dir`, which is
/// then renamed to `dir` (an existing `dir` is replaced only after `fill` succeeded). If `fill`
/// throws, the temporary folder is removed and `dir` is left as it was. Temporary siblings of
/// `dir` that a run killed before it could clean up left behind (their process is gone) are
/// removed first.
void write_dir_atomic(const std::filesystem::path& dir,
                      const std::function<void(const std::filesystem::path& tmp)>& fill);

/// `path` without trailing separators: "explained/" names the folder "explained" (whose
/// filename() would otherwise be empty).
std::filesystem::path without_trailing_separator(const std::filesystem::path& path);

/// `dir` joined with `name` as a message prints it: one separator between them whatever `dir`
/// ends with ("out/" and "out" both give "out/report.md"), repeated separators and "." segments
/// removed (lexically, without touching the filesystem). An empty `name` gives `dir` itself.
std::string display_path(const std::filesystem::path& dir, const std::string& name = "");

/// A temporary sibling name for `path` (same folder, so that rename(2) is atomic).
std::filesystem::path temp_sibling(const std::filesystem::path& path);

}  // namespace cohex
