#include "core/file_kind.h"

#include <filesystem>
#include <set>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/json_scan.h"
#include "core/pair_record.h"

namespace cohex {

const char* const kExpectedPairs =
    "labelled pairs: a split TSV (cohex split), a labelled pairs JSON Lines file or a datagen "
    "triplets file (JSON array or JSON Lines)";
const char* const kExpectedTriplets =
    "a datagen triplets file (a JSON array as the authors' datasets, or JSON Lines as cohex "
    "datagen writes for .jsonl)";
const char* const kExpectedPredictions =
    "a predictions JSON Lines file (from cohex predict, cohex eval or cohex rules)";
const char* const kExpectedTextPairs =
    "premise/hypothesis pairs: a premise/hypothesis TSV, a split TSV, pairs JSON Lines or a "
    "datagen triplets file";

const char* const kExpectedEpisodes =
    "a datagen episodes file (cohex datagen --episodes: one episode object or an array)";

const char* file_kind_name(FileKind kind) {
  switch (kind) {
    case FileKind::kMissing:
      return "missing";
    case FileKind::kFolder:
      return "a folder";
    case FileKind::kEmpty:
      return "an empty file";
    case FileKind::kTripletsArray:
      return "a datagen triplets file (JSON array)";
    case FileKind::kTripletsLines:
      return "a datagen triplets file (JSON Lines)";
    case FileKind::kEpisodes:
      return "a datagen episodes file (cohex datagen --episodes)";
    case FileKind::kPairsJsonl:
      return "a labelled pairs JSON Lines file";
    case FileKind::kTextPairsJsonl:
      return "an unlabelled premise/hypothesis JSON Lines file";
    case FileKind::kPredictions:
      return "a predictions JSON Lines file (from cohex predict, cohex eval or cohex rules)";
    case FileKind::kSplitTsv:
      return "a split TSV (cohex split)";
    case FileKind::kTwoColumnTsv:
      return "a two-column premise/hypothesis TSV (no labels)";
    case FileKind::kCsv:
      return "a comma-separated (CSV) file";
    case FileKind::kEvalReport:
      return "an eval report (report.json of cohex eval)";
    case FileKind::kGeneratorConfig:
      return "one JSON object (a datagen generator config)";
    case FileKind::kJsonLinesOther:
      return "JSON Lines of unknown records";
    case FileKind::kJsonMalformed:
      return "malformed JSON";
    case FileKind::kJsonOther:
      return "a JSON document of no known kind";
    case FileKind::kTextOther:
      return "a text file of no known kind";
  }
  return "a file of no known kind";
}

namespace {

// The end (one past the closing brace) of the JSON object starting at text[begin] == '{', or
// npos when the text ends first. Braces inside strings do not count.
size_t object_end(const std::string& text, size_t begin) {
  int depth = 0;
  size_t end = std::string::npos;
  for_each_json_bracket(text, begin, [&](size_t i, char c) {
    if (c == '{') {
      ++depth;
    } else if (c == '}' && --depth == 0) {
      end = i + 1;
      return false;
    }
    return true;
  });
  return end;
}

// The kind of a record by its keys; kJsonLinesOther when it has none of the known ones.
FileKind record_kind(const Json& r, bool lines) {
  if (r.contains("plan_until_failure")) {
    return lines ? FileKind::kTripletsLines : FileKind::kTripletsArray;
  }
  if (r.contains("plan") && r.contains("observations")) return FileKind::kEpisodes;
  const bool premise = r.contains("premise"), hypothesis = r.contains("hypothesis");
  if (premise && hypothesis) {
    return r.contains("label") ? FileKind::kPairsJsonl : FileKind::kTextPairsJsonl;
  }
  // A record with one of premise and hypothesis is a pair missing the other (its reader says).
  if (r.contains("label") && !premise && !hypothesis) return FileKind::kPredictions;
  return FileKind::kJsonLinesOther;
}

FileKind array_kind(const std::string& text, size_t open) {
  const size_t first = text.find_first_not_of(" \t\r\n", open + 1);
  if (first == std::string::npos) return FileKind::kJsonMalformed;
  if (text[first] == ']') return FileKind::kTripletsArray;  // datagen writes "[]" for none
  if (text[first] != '{') return FileKind::kJsonOther;
  const size_t end = object_end(text, first);
  if (end == std::string::npos) return FileKind::kJsonMalformed;
  const Json record = Json::parse(text.substr(first, end - first), nullptr, false);
  if (record.is_discarded()) return FileKind::kJsonMalformed;
  const FileKind kind = record_kind(record, false);
  return kind == FileKind::kTripletsArray || kind == FileKind::kEpisodes ? kind
                                                                         : FileKind::kJsonOther;
}

FileKind object_kind(const std::string& text, size_t open) {
  const size_t eol = text.find('\n', open);
  const Json line = Json::parse(text.substr(open, eol - open), nullptr, false);
  const bool more =
      eol != std::string::npos && text.find_first_not_of(" \t\r\n", eol) != std::string::npos;
  if (line.is_object()) {
    const FileKind kind = record_kind(line, true);
    // One line holding one object of no record's keys is a document, e.g. a config.
    if (kind != FileKind::kJsonLinesOther || more) return kind;
  }
  const Json doc = Json::parse(text.substr(open), nullptr, false);
  if (!doc.is_object()) return FileKind::kJsonMalformed;
  if (doc.contains("subsets")) return FileKind::kEvalReport;
  if (doc.contains("plan") && doc.contains("observations")) return FileKind::kEpisodes;
  const FileKind kind = record_kind(doc, true);
  if (kind != FileKind::kJsonLinesOther) return kind;
  // A record missing fields (its reader names them), else a document such as a config.
  for (const char* key : {"premise", "hypothesis", "task_id"}) {
    if (doc.contains(key)) return FileKind::kJsonLinesOther;
  }
  return FileKind::kGeneratorConfig;
}

FileKind text_kind(const std::string& text, size_t begin) {
  size_t eol = text.find('\n', begin);
  std::string header = text.substr(begin, eol == std::string::npos ? eol : eol - begin);
  if (!header.empty() && header.back() == '\r') header.pop_back();
  if (header.find('\t') == std::string::npos) {
    return header.find(',') != std::string::npos ? FileKind::kCsv : FileKind::kTextOther;
  }
  std::vector<std::string> columns;
  for (size_t from = 0;;) {
    const size_t tab = header.find('\t', from);
    columns.push_back(header.substr(from, tab == std::string::npos ? tab : tab - from));
    if (tab == std::string::npos) break;
    from = tab + 1;
  }
  if (columns == std::vector<std::string>{"premise", "hypothesis"}) return FileKind::kTwoColumnTsv;
  const std::set<std::string> names(columns.begin(), columns.end());
  const std::set<std::string> split(kPairColumns.begin(), kPairColumns.end());
  return names == split && columns.size() == split.size() ? FileKind::kSplitTsv
                                                          : FileKind::kTextOther;
}

}  // namespace

namespace {

// Where the content starts: after a UTF-8 byte-order mark.
size_t content_start(const std::string& text) {
  const std::string_view bom = "\xEF\xBB\xBF";
  return text.compare(0, bom.size(), bom) == 0 ? bom.size() : 0;
}

}  // namespace

char first_content_char(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r\n", content_start(text));
  return first == std::string::npos ? '\0' : text[first];
}

FileKind sniff_file_kind(const std::string& text) {
  const size_t start = content_start(text);
  const size_t first = text.find_first_not_of(" \t\r\n", start);
  if (first == std::string::npos) return FileKind::kEmpty;
  if (text[first] == '[') return array_kind(text, first);
  if (text[first] == '{') return object_kind(text, first);
  return text_kind(text, start);
}

FileKind detect_file_kind(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return FileKind::kMissing;
  if (std::filesystem::is_directory(path, ec)) return FileKind::kFolder;
  return sniff_file_kind(read_file(path));
}

bool is_triplets_kind(FileKind kind) {
  return kind == FileKind::kTripletsArray || kind == FileKind::kTripletsLines;
}

namespace {

std::string no_such(const std::string& path, const std::string& role, const std::string& what) {
  return (role.empty() ? "" : role + " ") + path + ": no such " + what;
}

}  // namespace

void check_exists(const std::string& path, const std::string& role, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw UserError(no_such(path, role, what));
}

std::string wrong_kind_message(const std::string& path,
                               FileKind found,
                               const std::string& role,
                               const std::string& expected) {
  if (found == FileKind::kMissing) return no_such(path, role, "file");
  return path + " is " + file_kind_name(found) + "; " +
         (role.empty() ? "expected " : role + " expects ") + expected;
}

}  // namespace cohex
