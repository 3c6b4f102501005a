#pragma once
// The one rule for every command that writes a folder: it may create the
// folder, or reuse/replace it when it holds a previous output of the same command; anything
// else is refused with exit 2, naming the folder and what is in it, unless the user passes
// --force. Even with --force, a folder whose loss would destroy the user's work is never taken:
// the working directory, any folder above it, the home folder, and any input of the command or
// folder holding one.
//
// Ownership is recorded in a marker file that the command writes into the folder (kOutputMarker,
// JSON {"command", "cohex_version"}). Folders written before markers existed are recognised by
// their run_info.json, whose "command" starts with "cohex <command>" (core/run_info.h).

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace cohex {

/// The marker file's name inside an output folder.
inline constexpr char kOutputMarker[] = ".cohex-output";

/// What a command says about the folder it is about to write.
struct OutputDirRule {
  std::string command;              // the owning command as typed, e.g. "eval" (in the marker)
  std::string flag = "--out";       // how the user named the folder, for messages
  bool force = false;               // --force: take a folder that is not this command's output
  std::vector<std::string> inputs;  // what the command reads; never the folder or inside it
};

/// How the folder was found.
enum class OutputDirState {
  kAbsent,   // does not exist yet
  kEmpty,    // an empty folder
  kOurs,     // a previous output of the same command
  kForeign,  // anything else, taken because of --force
};

/// Decides whether `dir` may be written under `rule`. Throws UserError (exit 2) when it may not:
/// a file rather than a folder; the working directory, one of its parents or $HOME; an input or
/// a folder holding one; another command's output or foreign files (without --force). Reads
/// only; call it before any expensive work so that a refusal costs nothing.
OutputDirState check_output_dir(const std::filesystem::path& dir, const OutputDirRule& rule);

/// The command that wrote `dir` according to its marker (or legacy run_info.json); "" if none.
std::string output_dir_owner(const std::filesystem::path& dir);

/// Writes the marker that makes `dir` an output of `command` (atomically).
void write_output_marker(const std::filesystem::path& dir, const std::string& command);

/// check_output_dir, then write_dir_atomic: `fill` builds the folder beside `dir`, the marker is
/// added, and the result is renamed into place (an old output of the same command, or a
/// --force'd folder, is replaced only after `fill` succeeded).
void write_output_dir(const std::filesystem::path& dir,
                      const OutputDirRule& rule,
                      const std::function<void(const std::filesystem::path& tmp)>& fill);

/// For commands that fill their folder in place (train, experiment): check_output_dir, then
/// create the folder if needed and write the marker. Returns how the folder was found.
OutputDirState claim_output_dir(const std::filesystem::path& dir, const OutputDirRule& rule);

/// Replaces every occurrence of `from` by `to` in the text files (.json, .jsonl, .md, .txt,
/// .html, .svg) under `dir`, so that a folder built under a temporary name records the paths it
/// will have once renamed into place (no recorded path may name the temporary).
void relocate_recorded_paths(const std::filesystem::path& dir,
                             const std::string& from,
                             const std::string& to);

}  // namespace cohex
