#pragma once
// The files `cohex tokenize` and `cohex predict` read and write: pairs in, JSONL out.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "model/predict.h"
#include "model/tokenizer.h"

namespace cohex::model {

/// (premise, hypothesis) pairs from a file: JSONL (one object per non-blank line with string
/// fields "premise" and "hypothesis"; other fields are ignored) when the first non-blank
/// character is '{', else a split TSV as `cohex split` writes (core/pair_record.h). Errors are
/// UserErrors naming the file, the line and the field.
std::vector<std::pair<std::string, std::string>> read_text_pairs(const std::filesystem::path& path);

/// One JSONL line (with '\n') for `cohex tokenize`: {"tokens", "input_ids", "token_type_ids"}.
std::string encoding_jsonl(const Encoding& encoding);

/// One JSONL line (with '\n') for `cohex predict`: {"logits", "probs", "label", "coherence"},
/// coherence null when the model's labels have no coherence names.
std::string prediction_jsonl(const Prediction& prediction);

/// The JSONL of `cohex tokenize`: one encoding_jsonl line per pair (encode_pair, `max_length`).
std::string tokenize_pairs_jsonl(const Tokenizer& tokenizer,
                                 const std::vector<std::pair<std::string, std::string>>& pairs,
                                 int max_length);

/// The JSONL of `cohex predict`: one prediction_jsonl line per prediction, in order.
std::string predictions_jsonl(const std::vector<Prediction>& predictions);

}  // namespace cohex::model
