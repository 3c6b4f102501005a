#pragma once
// SHA-256 (FIPS 180-4), for recognising known files by content: the authors' preprocessed
// split files (data/split.h: resolve_unseen_task_types), whose SHA256SUMS ship with them.

#include <string>

namespace cohex {

/// The SHA-256 of `data` as 64 lowercase hex digits.
std::string sha256_hex(const std::string& data);

/// The SHA-256 of a file's bytes; UserError naming the file when it cannot be read.
std::string sha256_file_hex(const std::string& path);

}  // namespace cohex
