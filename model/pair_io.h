#pragma once
// The files `cohex tokenize` and `cohex predict` read and write: pairs in, JSONL out.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "core/json_fields.h"
#include "core/pair_record.h"
#include "model/predict.h"
#include "model/tokenizer.h"

namespace cohex::model {

/// One pair as read from a file, with its split-TSV identity when the file has one.
struct TextPair {
  std::string premise;
  std::string hypothesis;
  std::string task_id;       // the split TSV's task_id ("" for JSONL without one)
  std::string premise_type;  // the split TSV's premise_type ("" for JSONL without one)
};

/// The pairs of a file, as read_text_pairs reads them, with task_id and premise_type kept (from
/// the TSV's columns, or from JSONL fields of those names when present). A file of another kind
/// (core/file_kind.h: predictions, episodes, a triplets file, whose pairs datagen's
/// read_pairs_file gives, ...) is refused naming the kind found and what `role` (the flag, e.g.
/// "--data"; may be empty) expects; a missing path is "<role> <path>: no such file".
std::vector<TextPair> read_pair_rows(const std::filesystem::path& path,
                                     const std::string& role = "");

/// read_pair_rows of a file's text, read once (so a pipe such as /dev/stdin works); `source`
/// names it in messages.
std::vector<TextPair> parse_pair_rows(const std::string& text,
                                      const std::string& source,
                                      const std::string& role = "");

/// Labelled pairs as rows (premise, hypothesis, task_id, premise_type).
std::vector<TextPair> pair_rows_of(const std::vector<PairRecord>& records);

/// (premise, hypothesis) pairs from a file: JSONL (one object per non-blank line with string
/// fields "premise" and "hypothesis"; other fields are ignored) when the first non-blank
/// character is '{', else a TSV: two columns with the header "premise<TAB>hypothesis", or a
/// split TSV as `cohex split` writes (core/pair_record.h). Errors are UserErrors naming the
/// file, the line and the field.
std::vector<std::pair<std::string, std::string>> read_text_pairs(const std::filesystem::path& path);

/// One JSONL line (with '\n') for `cohex tokenize`: {"tokens", "input_ids", "token_type_ids"}.
std::string encoding_jsonl(const Encoding& encoding);

/// The key of each output index in predictions files: the coherence letter (C, E, N) when every
/// label of the model maps to one (coherence_labels), else the model's own label names.
std::vector<std::string> prediction_keys(const ClassifierConfig& config);

/// The object of one prediction_jsonl line (for writers that embed it, e.g. `cohex serve`).
OrderedJson prediction_json(const Prediction& prediction,
                            const std::vector<std::string>& keys,
                            const TextPair* row = nullptr);

/// One JSONL line (with '\n') in the predictions format that `cohex eval --predictions` reads
/// (one predictions format for every command): {"task_id", "premise_type" (when `row` has them),
/// "label" (keys[label_index]), "probs" (an object keyed by `keys`), "logits" (the model's output
/// order), "model_label" (the model's own name of the label)}.
std::string prediction_jsonl(const Prediction& prediction,
                             const std::vector<std::string>& keys,
                             const TextPair* row = nullptr);

/// The JSONL of `cohex tokenize`: one encoding_jsonl line per pair (encode_pair, `max_length`).
std::string tokenize_pairs_jsonl(const Tokenizer& tokenizer,
                                 const std::vector<std::pair<std::string, std::string>>& pairs,
                                 int max_length);

/// The JSONL of `cohex predict`: one prediction_jsonl line per prediction, in order; `rows`
/// (empty, or one per prediction) gives each line its task_id and premise_type.
std::string predictions_jsonl(const std::vector<Prediction>& predictions,
                              const std::vector<std::string>& keys,
                              const std::vector<TextPair>& rows = {});

}  // namespace cohex::model
