#pragma once
// The interface every encoder in the model zoo implements: a sequence-pair classifier whose
// parameter names are the Hugging Face state-dict keys, so checkpoints load by name.

#include <torch/torch.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/labels.h"

namespace cohex::model {

/// One padded batch. All tensors are int64 and [batch, seq].
struct Batch {
  torch::Tensor input_ids;       // token ids, padded with the tokenizer's pad id
  torch::Tensor attention_mask;  // 1 for real tokens, 0 for padding
  torch::Tensor token_type_ids;  // segment ids; undefined when the model has none (RoBERTa)
};

/// The fields of config.json that every architecture shares.
struct ClassifierConfig {
  std::string model_type;             // "deberta-v2", "bert" or "roberta"
  std::vector<std::string> id2label;  // label name per output index (from id2label)
  double initializer_range = 0.02;    // std of the normal init for missing weights
  Json raw;                           // the whole config.json, kept for export
};

/// Base class of the encoders (DeBERTa-v2, BERT, RoBERTa), a torch::nn::Module.
///
/// Assumptions: inputs are right- or left-padded batches with an attention mask; outputs are
/// logits in the model's own label order (config.id2label). Dropout follows train()/eval().
class SequenceClassifierImpl : public torch::nn::Module {
 public:
  ~SequenceClassifierImpl() override = default;

  /// Final hidden states of the encoder, [batch, seq, hidden].
  virtual torch::Tensor encode(const Batch& batch) = 0;

  /// Logits from the hidden states, [batch, num_labels] (pooler/head on the first token).
  virtual torch::Tensor classify(const torch::Tensor& hidden) = 0;

  /// The hidden states `classify` reads, [batch, rows, hidden] with the first token in row 0.
  /// By default all of encode(); an architecture may return fewer rows when it can skip work no
  /// logit depends on (DeBERTa-v2 in eval mode runs its last layer for the first token only).
  virtual torch::Tensor encode_for_head(const Batch& batch) { return encode(batch); }

  /// encode_for_head + classify: logits [batch, num_labels].
  torch::Tensor forward(const Batch& batch) { return classify(encode_for_head(batch)); }

  /// The architecture's config (id2label, model_type, the raw config.json).
  virtual const ClassifierConfig& config() const = 0;

  /// Whether the model reads Batch::token_type_ids (false for RoBERTa-style models).
  virtual bool uses_token_type_ids() const = 0;

  /// The longest input, in tokens with the special ones, that the architecture can embed (its
  /// absolute position rows); 0 when unlimited (DeBERTa-v3's relative positions only).
  virtual int64_t max_input_length() const { return 0; }
};

using SequenceClassifier = std::shared_ptr<SequenceClassifierImpl>;

/// Reads the fields every architecture shares from a config.json object, as Hugging Face's
/// PretrainedConfig does: model_type, id2label (keys "0".."n-1", any order in the file; when
/// absent, num_labels (default 2) labels named LABEL_0, LABEL_1, ...), initializer_range; `raw`
/// keeps the whole object. Errors are UserErrors naming `source` and the key.
ClassifierConfig parse_classifier_config(const Json& config, const std::string& source);

/// The coherence label (E/N/C) for each output index of `config`, mapped by label name
/// (coherence_from_label_name). Throws UserError naming the unmappable label when some name
/// is neither entailment/neutral/contradiction nor E/N/C.
std::vector<Coherence> coherence_labels(const ClassifierConfig& config);

}  // namespace cohex::model
