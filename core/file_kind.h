#pragma once
// What kind of data file a path holds, told by its content, never by its name: the one place
// where every reader of pairs, triplets and predictions decides what it was given. A reader
// accepts the kinds it can read and refuses the others with a message naming both the kind it
// found and the kind it wanted (wrong_kind_message).

#include <string>

namespace cohex {

/// The kinds of file cohex's commands write and read.
enum class FileKind {
  kMissing,          // no such file
  kFolder,           // a directory
  kEmpty,            // nothing but white space
  kTripletsArray,    // triplets as a JSON array (the authors' datasets, `cohex datagen` .json)
  kTripletsLines,    // triplets as JSON Lines (`cohex datagen` .jsonl)
  kEpisodes,         // `cohex datagen --episodes`: one episode object or an array of them
  kPairsJsonl,       // labelled pairs as JSON Lines (premise, hypothesis, label)
  kTextPairsJsonl,   // unlabelled pairs as JSON Lines (premise, hypothesis)
  kPredictions,      // predictions JSON Lines (`cohex predict`, `cohex eval`, `cohex rules`)
  kSplitTsv,         // the six-column split TSV (`cohex split`, the authors' preprocessed/)
  kTwoColumnTsv,     // a premise<TAB>hypothesis TSV (unlabelled pairs)
  kCsv,              // comma-separated columns
  kEvalReport,       // report.json of `cohex eval`
  kGeneratorConfig,  // one JSON object that is none of the above (a datagen config)
  kJsonLinesOther,   // JSON Lines whose first record has none of the keys above
  kJsonMalformed,    // starts like JSON ('[' or '{') but does not parse
  kJsonOther,        // a JSON document of no kind above (an array of numbers, ...)
  kTextOther,        // text of no kind above (a TSV with other columns, ...)
};

/// The kind, as a phrase for messages: "a datagen triplets file (JSON Lines)", ...
const char* file_kind_name(FileKind kind);

/// The kind of `text` (a leading UTF-8 byte-order mark skipped). JSON is told by the keys of its
/// first record: plan_until_failure (triplets), plan and observations (episodes), premise and
/// hypothesis (pairs, labelled when it has label), label alone (predictions), subsets (an eval
/// report); text by its first line: the six split columns in any order, premise and hypothesis,
/// or commas and no tab (CSV). Only the first record is parsed, so that a malformed later record
/// is left to the reader, whose message names its line.
FileKind sniff_file_kind(const std::string& text);

/// The first character of `text` that is not white space, after a UTF-8 byte-order mark; '\0'
/// when there is none.
char first_content_char(const std::string& text);

/// The kind of the file at `path`: kMissing, kFolder, else sniff_file_kind of its content.
FileKind detect_file_kind(const std::string& path);

/// Triplets in either layout.
bool is_triplets_kind(FileKind kind);

/// Throws the UserError "<role> <path>: no such <what>" (role may be empty) when nothing is at
/// `path`: said before anything else about the path is checked.
void check_exists(const std::string& path,
                  const std::string& role,
                  const std::string& what = "file");

/// The refusal of a file of the wrong kind: "<path> is <found>; <role> expects <expected>", or
/// "...; expected <expected>" when `role` is empty; for kMissing "<role> <path>: no such file".
std::string wrong_kind_message(const std::string& path,
                               FileKind found,
                               const std::string& role,
                               const std::string& expected);

/// What the pairs, triplets and predictions readers expect, for wrong_kind_message.
extern const char* const kExpectedPairs;
extern const char* const kExpectedTriplets;
extern const char* const kExpectedPredictions;
extern const char* const kExpectedTextPairs;
extern const char* const kExpectedEpisodes;

}  // namespace cohex
