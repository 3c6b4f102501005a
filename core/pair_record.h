#pragma once
// The unit every model, trainer and evaluator consumes: one premise/hypothesis pair, and the
// split TSV files that hold them (the layout of the authors' preprocessed/{train,val,test}.csv).

#include <string>
#include <utility>
#include <vector>

namespace cohex {

/// One (premise, hypothesis) pair built from a triplet (paper Sec. IV-A).
struct PairRecord {
  std::string task_id;       // the triplet's task_id, e.g. "boilWater-h5l377nj-autogen_dropped_e"
  std::string task_type;     // lower-case words, e.g. "boil water"
  std::string premise_type;  // "plan" or "observation"
  std::string premise;       // the graphic explanation rendered as text
  std::string hypothesis;    // the textual explanation
  std::string label;         // "E", "N" or "C"
};

/// The header line of a split file, in column order.
extern const std::vector<std::string> kPairColumns;

/// Formats one field as pandas' `to_csv(sep="\t")` does with csv.QUOTE_MINIMAL: quoted (with
/// inner quotes doubled) when it holds a tab, a quote, '\r' or '\n'.
/// ('\r' is quoted as by CPython >= 3.11.9 / 3.12.3, gh-67044; older versions left it bare, which
/// pandas cannot read back. The authors' preprocessed files hold no field that needs quotes.)
std::string quote_tsv_field(const std::string& field);

/// Serialises pairs as a split TSV: header, then one line per pair, '\n' line ends.
std::string format_pairs_tsv(const std::vector<PairRecord>& pairs);

/// Parses a split TSV (the header must name the six columns, in any order; extra columns are
/// an error). Quoted fields may hold tabs, quotes and newlines. Errors are UserErrors naming
/// `source`, the line and the column.
std::vector<PairRecord> parse_pairs_tsv(const std::string& text, const std::string& source);

/// Reads a split TSV file (see parse_pairs_tsv).
std::vector<PairRecord> read_pairs_tsv(const std::string& path);

/// Parses labelled pairs as JSON Lines (one pairs format everywhere): one object per
/// non-blank line with string fields "premise", "hypothesis" and "label" (E, N or C) and
/// optional "task_id", "task_type" and "premise_type" (plan or observation); other fields (a
/// prediction's "probs", ...) are ignored. Errors name `source`, the line and the field.
std::vector<PairRecord> parse_pairs_jsonl(const std::string& text, const std::string& source);

/// Serialises pairs as the JSON Lines parse_pairs_jsonl reads: one object per pair with
/// task_id, task_type, premise_type (left out when empty), premise, hypothesis and label.
std::string format_pairs_jsonl(const std::vector<PairRecord>& pairs);

/// Labelled pairs in either format, chosen by content: JSON Lines when the first non-blank
/// character is '{', else a split TSV.
std::vector<PairRecord> parse_labelled_pairs(const std::string& text, const std::string& source);

/// Unlabelled pairs of a two-column TSV whose header is "premise<TAB>hypothesis" (the input of
/// predict and tokenize); `matched` is false when the header is not those two columns.
struct TextPairRows {
  std::vector<std::pair<std::string, std::string>> pairs;  // (premise, hypothesis) per row
  bool matched = false;  // whether the header was premise, hypothesis
};
TextPairRows parse_two_column_tsv(const std::string& text, const std::string& source);

/// Writes a split TSV file atomically.
void write_pairs_tsv(const std::string& path, const std::vector<PairRecord>& pairs);

}  // namespace cohex
