#pragma once
// What every fuzz target (fuzz/*_fuzz.cpp) shares: writing the input where the reader
// expects a file, and the invariant that a reader either returns a valid object or refuses the
// input with a UserError that names it. Anything else (another exception, a sanitizer report, a
// broken invariant) is a crash: libFuzzer saves the input, and fuzz_replay fails its test.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cohex::fuzz {

/// A broken invariant of a target (not a UserError: the reader accepted something wrong).
class InvariantBroken : public std::logic_error {
 public:
  explicit InvariantBroken(const std::string& what) : std::logic_error(what) {}
};

/// Throws InvariantBroken(what) unless `ok`.
void check(bool ok, const std::string& what);

/// The input as a string.
std::string bytes_of(const uint8_t* data, size_t size);

/// This process's scratch folder (under TMPDIR, removed at exit), where inputs become files.
const std::filesystem::path& scratch();

/// Removes the scratch folder now (fuzz_replay, whose run in a fork of the test server ends with
/// _exit, so that no destructor would).
void remove_scratch();

/// Writes the input to scratch() / name (replacing the previous input's) and returns the path.
std::filesystem::path write_input(const std::string& name, const uint8_t* data, size_t size);

/// Separates the files of a multi-file input (a model folder's config.json, vocabulary, ...).
constexpr const char* kFileSeparator = "\n=====\n";

/// Splits the input at kFileSeparator and writes part i to scratch() / names[i] (an input with
/// fewer parts has fewer files: the others are removed; parts beyond names are ignored). Returns
/// the folder. A target must always pass the same names.
std::filesystem::path write_parts(const std::vector<std::string>& names,
                                  const uint8_t* data,
                                  size_t size);

/// Runs `read`. A UserError is the clean refusal, as long as its message names `source` (the
/// file or folder the command would name); a UserError that does not is InvariantBroken. Other
/// exceptions propagate. Returns whether `read` returned normally.
bool accepted(const std::string& source, const std::function<void()>& read);

/// How many reads accepted() saw succeed and refused, for fuzz_replay's summary (a seed corpus
/// should not be all refusals).
struct Tally {
  long read = 0, refused = 0;
};
Tally& tally();

}  // namespace cohex::fuzz
