#pragma once
// BERT (BertForSequenceClassification) in LibTorch, with Hugging Face's parameter names, and the
// embeddings/encoder RoBERTa shares (transformers 4.27 modeling_bert.py; modeling_roberta.py
// copies these classes).

#include <torch/torch.h>

#include <cstdint>
#include <optional>
#include <string>

#include "model/activation.h"
#include "model/classifier.h"
#include "model/linear.h"

namespace cohex::model {

/// The fields of a BERT/RoBERTa config.json (BertConfig / RobertaConfig; defaults are BertConfig's,
/// parse_bert_config takes RoBERTa's where they differ).
struct BertConfig {
  ClassifierConfig common;                    // model_type, id2label, initializer_range, raw
  int64_t vocab_size = 30522;                 // rows of word_embeddings
  int64_t hidden_size = 768;                  // model width
  int64_t num_hidden_layers = 12;             // encoder layers
  int64_t num_attention_heads = 12;           // heads per layer (divides hidden_size)
  int64_t intermediate_size = 3072;           // feed-forward width
  std::string hidden_act = "gelu";            // ACT2FN name of the feed-forward activation
  double hidden_dropout_prob = 0.1;           // dropout on embeddings and sublayer outputs
  double attention_probs_dropout_prob = 0.1;  // dropout on attention probabilities
  int64_t max_position_embeddings = 512;      // rows of position_embeddings
  int64_t type_vocab_size = 2;                // rows of token_type_embeddings
  double layer_norm_eps = 1e-12;              // LayerNorm epsilon
  int64_t pad_token_id = 0;                   // padding_idx of the embeddings
  std::optional<double> classifier_dropout;   // head dropout; nullopt: hidden_dropout_prob
  bool roberta = false;  // RoBERTa: position_embeddings have padding_idx, ids count from it
};

/// Reads a BERT-family config.json. `roberta` selects RobertaConfig's defaults (pad_token_id 1,
/// vocab_size 50265). Unsupported settings are UserErrors naming `source` and the field:
/// position_embedding_type other than "absolute", is_decoder / add_cross_attention true, an
/// unknown hidden_act, hidden_size not a multiple of num_attention_heads.
BertConfig parse_bert_config(const Json& config, const std::string& source, bool roberta = false);

/// The longest input, in tokens with the special ones, that `config`'s absolute position rows
/// embed: max_position_embeddings, less padding_idx + 1 for RoBERTa (whose position ids start
/// after padding_idx, so those rows are never inputs).
int64_t max_input_length(const BertConfig& config);

/// BertEmbeddings: word + absolute position + token type embeddings, LayerNorm, dropout.
class BertEmbeddingsImpl : public torch::nn::Module {
 public:
  explicit BertEmbeddingsImpl(const BertConfig& config);

  /// ids, token_type_ids, position_ids: [batch, seq] int64 → [batch, seq, hidden].
  torch::Tensor forward(const torch::Tensor& input_ids,
                        const torch::Tensor& token_type_ids,
                        const torch::Tensor& position_ids);

  torch::nn::Embedding word_embeddings{nullptr}, position_embeddings{nullptr},
      token_type_embeddings{nullptr};
  torch::nn::LayerNorm layer_norm{nullptr};
  torch::nn::Dropout dropout{nullptr};
};
TORCH_MODULE(BertEmbeddings);

/// BertEncoder: `num_hidden_layers` post-LayerNorm transformer layers ("layer.N.*").
class BertEncoderImpl : public torch::nn::Module {
 public:
  explicit BertEncoderImpl(const BertConfig& config);

  /// hidden [batch, seq, hidden], attention_mask [batch, seq] (1 = token) → [batch, seq, hidden];
  /// with `first_token_only` the last layer computes the first token only → [batch, 1, hidden].
  torch::Tensor forward(torch::Tensor hidden,
                        const torch::Tensor& attention_mask,
                        bool first_token_only = false);

 private:
  torch::nn::ModuleList layers_{nullptr};
};
TORCH_MODULE(BertEncoder);

/// Initialises every Linear, Embedding and LayerNorm under `module` as Hugging Face's
/// BertPreTrainedModel._init_weights: normal(0, std) weights, zero biases, the padding row of an
/// embedding zero, LayerNorm weight 1 and bias 0.
void init_bert_weights(torch::nn::Module& module, double std);

/// BertForSequenceClassification: bert.{embeddings,encoder,pooler}, dropout, classifier.
class BertForSequenceClassificationImpl : public SequenceClassifierImpl {
 public:
  explicit BertForSequenceClassificationImpl(BertConfig config);

  torch::Tensor encode(const Batch& batch) override;
  /// In eval mode the last layer runs for [CLS] only: the pooler reads nothing else.
  torch::Tensor encode_for_head(const Batch& batch) override;
  torch::Tensor classify(const torch::Tensor& hidden) override;
  const ClassifierConfig& config() const override { return config_.common; }
  bool uses_token_type_ids() const override { return true; }
  int64_t max_input_length() const override { return model::max_input_length(config_); }

 private:
  torch::Tensor run(const Batch& batch, bool first_token_only);

  BertConfig config_;
  BertEmbeddings embeddings_{nullptr};
  BertEncoder encoder_{nullptr};
  Linear pooler_{nullptr}, classifier_{nullptr};
  torch::nn::Dropout dropout_{nullptr};
};

/// A randomly initialised BertForSequenceClassification from a config.json object.
SequenceClassifier make_bert(const Json& config, const std::string& source);

}  // namespace cohex::model
