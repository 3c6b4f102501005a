#pragma once
// RoBERTa (RobertaForSequenceClassification) in LibTorch, with Hugging Face's parameter names
// (transformers 4.27 modeling_roberta.py). The encoder is BERT's (model/bert.h).

#include <torch/torch.h>

#include <string>

#include "model/bert.h"
#include "model/classifier.h"
#include "model/linear.h"

namespace cohex::model {

/// Position ids as RoBERTa numbers them (create_position_ids_from_input_ids): real tokens count
/// padding_idx + 1, padding_idx + 2, ... from the left; padding tokens get padding_idx.
/// input_ids [batch, seq] → [batch, seq] int64.
torch::Tensor roberta_position_ids(const torch::Tensor& input_ids, int64_t padding_idx);

/// RobertaForSequenceClassification: roberta.{embeddings,encoder} (no pooler) and the head
/// classifier.dense → tanh → classifier.out_proj on the first token (<s>). Token types are not
/// read (uses_token_type_ids() is false): the embeddings add type 0, as RobertaModel does when
/// given none.
class RobertaForSequenceClassificationImpl : public SequenceClassifierImpl {
 public:
  explicit RobertaForSequenceClassificationImpl(BertConfig config);

  torch::Tensor encode(const Batch& batch) override;
  /// In eval mode the last layer runs for <s> only: the head reads nothing else.
  torch::Tensor encode_for_head(const Batch& batch) override;
  torch::Tensor classify(const torch::Tensor& hidden) override;
  const ClassifierConfig& config() const override { return config_.common; }
  bool uses_token_type_ids() const override { return false; }
  int64_t max_input_length() const override { return model::max_input_length(config_); }

 private:
  torch::Tensor run(const Batch& batch, bool first_token_only);

  BertConfig config_;
  BertEmbeddings embeddings_{nullptr};
  BertEncoder encoder_{nullptr};
  Linear dense_{nullptr}, out_proj_{nullptr};
  torch::nn::Dropout dropout_{nullptr};
};

/// A randomly initialised RobertaForSequenceClassification from a config.json object (RoBERTa
/// defaults: pad_token_id 1, vocab_size 50265; unsupported fields as in parse_bert_config).
SequenceClassifier make_roberta(const Json& config, const std::string& source);

}  // namespace cohex::model
