#pragma once
// DeBERTa-v2/v3 sequence classifier (model_type "deberta-v2"), reproducing Hugging Face
// Transformers 4.27 modeling_deberta_v2.py (DebertaV2ForSequenceClassification): disentangled
// attention with content->position (c2p) and position->content (p2c) terms, log-bucketed or
// clamped relative positions, the context pooler and the classifier. Parameter names are the
// Hugging Face state-dict keys, so checkpoints load by name (model/weights.h, load_weights).

#include <torch/torch.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "model/activation.h"
#include "model/classifier.h"
#include "model/linear.h"

namespace cohex::model {

/// config.json of a DeBERTa-v2/v3 model, typed. Defaults are those of transformers 4.27
/// DebertaV2Config (and of the getattr defaults the modeling code uses for optional keys).
struct DebertaV2Config {
  ClassifierConfig base;                      // model_type, id2label, initializer_range, raw json
  int64_t vocab_size = 128100;                // rows of word_embeddings
  int64_t hidden_size = 1536;                 // width of the encoder
  int64_t num_hidden_layers = 24;             // encoder layers
  int64_t num_attention_heads = 24;           // heads per layer
  int64_t attention_head_size = 0;            // per-head width; 0 = hidden_size / heads
  int64_t intermediate_size = 6144;           // feed-forward width
  std::string hidden_act = "gelu";            // ACT2FN name of the feed-forward activation
  double hidden_dropout_prob = 0.1;           // dropout on hidden states and rel. embeddings
  double attention_probs_dropout_prob = 0.1;  // dropout on attention probabilities
  int64_t max_position_embeddings = 512;      // absolute positions; also max_relative fallback
  int64_t type_vocab_size = 0;                // token-type rows; 0 = no token_type_embeddings
  double layer_norm_eps = 1e-7;               // eps of every LayerNorm
  bool relative_attention = false;            // disentangled relative attention on/off
  int64_t max_relative_positions = -1;        // < 1 means max_position_embeddings
  std::optional<int64_t> pad_token_id = 0;    // padding_idx of word_embeddings (null = none)
  bool position_biased_input = true;          // add absolute position embeddings
  bool c2p = false;                           // "c2p" in pos_att_type
  bool p2c = false;                           // "p2c" in pos_att_type
  double pooler_dropout = 0.0;                // dropout before the pooler dense
  std::string pooler_hidden_act = "gelu";     // ACT2FN name of the pooler activation
  int64_t pooler_hidden_size = 0;             // pooler width; 0 = hidden_size (must equal it)
  std::optional<double> cls_dropout;          // dropout before the classifier; none = hidden's
  int64_t embedding_size = 0;                 // embedding width; 0 = hidden_size (else embed_proj)
  bool share_att_key = false;                 // relative terms reuse query_proj/key_proj
  int64_t position_buckets = -1;              // > 0: log-bucketed relative positions
  bool norm_rel_ebd_layer_norm = false;       // "layer_norm" in norm_rel_ebd
  int64_t conv_kernel_size = 0;               // > 0: ConvLayer after the first layer
  int64_t conv_groups = 1;                    // groups of the ConvLayer's Conv1d
  std::string conv_act = "tanh";              // ACT2FN name of the ConvLayer activation
  std::vector<std::string> ignored_keys;      // config keys no part of DeBERTa reads

  /// Number of output labels (base.id2label.size()).
  int64_t num_labels() const { return static_cast<int64_t>(base.id2label.size()); }
  /// Per-head width (attention_head_size, or hidden_size / num_attention_heads).
  int64_t head_size() const;
  /// max_relative_positions with −1 (any value < 1) resolved to max_position_embeddings.
  int64_t resolved_max_relative_positions() const;
  /// Half the number of relative-embedding rows: position_buckets if > 0, else the resolved
  /// max_relative_positions (the modeling code's pos_ebd_size / att_span).
  int64_t attention_span() const;
  /// 1 + the number of relative terms (c2p, p2c): scores are divided by sqrt(head × this).
  int64_t scale_factor() const { return 1 + (c2p ? 1 : 0) + (p2c ? 1 : 0); }
};

/// Parses and validates a DeBERTa-v2 config.json object. `source` (the file) prefixes every
/// error. Keys Hugging Face's DeBERTa reads are typed and checked; a value the implementation
/// cannot reproduce (an even conv_kernel_size, pooler_hidden_size != hidden_size, an unknown
/// activation or pos_att_type entry) is a UserError naming the key. PretrainedConfig's generic
/// keys (architectures, torch_dtype, …) are accepted; any other key is ignored, as Hugging Face
/// ignores it, and listed in ignored_keys.
DebertaV2Config parse_deberta_v2_config(const Json& config, const std::string& source);

/// The longest input `config` can embed: max_position_embeddings when position_biased_input
/// (DeBERTa-v2's absolute positions), else 0 (unlimited: v3 has relative positions only).
int64_t max_input_length(const DebertaV2Config& config);

/// Options of this implementation that do not change the model's function.
struct DebertaV2Options {
  bool trim_relative_span = true;  // project only the relative-embedding rows the batch's
                                   // length can reach (identical results, less work)
};

/// transformers 4.27 make_log_bucket_position: relative positions [any shape] int64 →
/// log-bucketed positions (identity for |d| <= bucket_size / 2), computed in float32 as the
/// reference does so that ceil() rounds alike.
torch::Tensor make_log_bucket_position(const torch::Tensor& relative_pos,
                                       int64_t bucket_size,
                                       int64_t max_position);

/// transformers 4.27 build_relative_position: [query_size, key_size] int64 of q − k, log-bucketed
/// when bucket_size > 0 and max_position > 0 (no leading batch dimension).
torch::Tensor build_relative_position(int64_t query_size,
                                      int64_t key_size,
                                      int64_t bucket_size,
                                      int64_t max_position);

/// Dropout as DeBERTa's StableDropout: active only in training and only for p > 0.
class StableDropoutImpl : public torch::nn::Module {
 public:
  explicit StableDropoutImpl(double p) : p_(p) {}
  torch::Tensor forward(const torch::Tensor& x);

 private:
  double p_;
};
TORCH_MODULE(StableDropout);

/// Which rows of the relative-embedding table a sequence length uses and where each attention
/// score reads them. Rows are relative to `first_row` (0 unless trimmed).
struct RelativeAttentionIndex {
  torch::Tensor c2p;      // [seq, seq] int64: row for query i, key j (content→position)
  torch::Tensor p2c;      // [seq, seq] int64: row for key i, query j (position→content, before
                          // the transpose, as the reference gathers it)
  int64_t first_row = 0;  // first row of rel_embeddings used
  int64_t num_rows = 0;   // rows used, starting at first_row
};

/// Word (+ absolute position) (+ token type) embeddings → embed_proj → LayerNorm → × mask.
class DebertaV2EmbeddingsImpl : public torch::nn::Module {
 public:
  explicit DebertaV2EmbeddingsImpl(const DebertaV2Config& config);
  /// input_ids, token_type_ids (may be undefined), mask [batch, seq] → [batch, seq, hidden].
  torch::Tensor forward(const torch::Tensor& input_ids,
                        const torch::Tensor& token_type_ids,
                        const torch::Tensor& mask);
  /// As forward with the word lookup already done: `word_embeds` [batch, seq, embedding_size]
  /// (transformers 4.27 inputs_embeds) gets the position and token-type embeddings, embed_proj,
  /// LayerNorm, the mask and dropout exactly as looked-up rows do.
  torch::Tensor forward_embeds(const torch::Tensor& word_embeds,
                               const torch::Tensor& token_type_ids,
                               const torch::Tensor& mask);
  /// word_embeddings, [vocab_size, embedding_size] (the table an MLM decoder is tied to).
  torch::nn::Embedding word_embeddings() const { return word_embeddings_; }

 private:
  bool position_biased_input_;
  int64_t type_vocab_size_;
  torch::nn::Embedding word_embeddings_{nullptr};
  torch::nn::Embedding position_embeddings_{nullptr};
  torch::nn::Embedding token_type_embeddings_{nullptr};
  Linear embed_proj_{nullptr};
  torch::nn::LayerNorm layer_norm_{nullptr};
  StableDropout dropout_{nullptr};
};
TORCH_MODULE(DebertaV2Embeddings);

/// DisentangledSelfAttention (attention.self): content attention plus c2p/p2c relative terms.
class DisentangledSelfAttentionImpl : public torch::nn::Module {
 public:
  explicit DisentangledSelfAttentionImpl(const DebertaV2Config& config);
  /// hidden [batch, seq, hidden], mask [batch, 1, seq, seq] bool, rel_embeddings
  /// [index.num_rows, hidden] (undefined without relative attention) → [batch, q, heads×d],
  /// where q = seq, or 1 with `first_query_only` (only the first token attends; keys and values
  /// are still every token).
  torch::Tensor forward(const torch::Tensor& hidden,
                        const torch::Tensor& mask,
                        const RelativeAttentionIndex& index,
                        const torch::Tensor& rel_embeddings,
                        bool first_query_only = false);

 private:
  // [batch, seq, heads×d] → [batch, heads, seq, d]; rel [rows, heads×d] → [1, heads, rows, d].
  torch::Tensor split_heads(const torch::Tensor& x) const;
  // Adds the c2p and p2c terms (unscaled) to `scores` [batch, heads, q, seq] in place; query
  // [batch, heads, q, d] holds the first q positions, key [batch, heads, seq, d] all of them.
  void add_relative_scores(torch::Tensor& scores,
                           const torch::Tensor& query,
                           const torch::Tensor& key,
                           const RelativeAttentionIndex& index,
                           const torch::Tensor& rel_embeddings);

  int64_t heads_;
  int64_t head_size_;
  bool relative_attention_;
  bool share_att_key_;
  bool c2p_;
  bool p2c_;
  float scale_;  // sqrt(head_size × scale_factor), in float32 as the reference computes it
  Linear query_proj_{nullptr}, key_proj_{nullptr}, value_proj_{nullptr};
  Linear pos_key_proj_{nullptr}, pos_query_proj_{nullptr};
  StableDropout pos_dropout_{nullptr};
  StableDropout dropout_{nullptr};
};
TORCH_MODULE(DisentangledSelfAttention);

/// dense → dropout → LayerNorm(x + residual): attention.output and output of a layer.
class DebertaV2SelfOutputImpl : public torch::nn::Module {
 public:
  DebertaV2SelfOutputImpl(int64_t in_features, const DebertaV2Config& config);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& residual);

 private:
  Linear dense_{nullptr};
  torch::nn::LayerNorm layer_norm_{nullptr};
  StableDropout dropout_{nullptr};
};
TORCH_MODULE(DebertaV2SelfOutput);

/// One encoder layer: attention.{self,output}, intermediate.dense, output.{dense,LayerNorm}.
class DebertaV2LayerImpl : public torch::nn::Module {
 public:
  explicit DebertaV2LayerImpl(const DebertaV2Config& config);
  /// [batch, seq, hidden] → [batch, seq, hidden], or [batch, 1, hidden] (the first token's
  /// output only) with `first_query_only`.
  torch::Tensor forward(const torch::Tensor& hidden,
                        const torch::Tensor& mask,
                        const RelativeAttentionIndex& index,
                        const torch::Tensor& rel_embeddings,
                        bool first_query_only = false);

 private:
  Activation act_;
  std::shared_ptr<torch::nn::Module> attention_;  // holds "self" and "output" (HF key names)
  DisentangledSelfAttention self_{nullptr};
  DebertaV2SelfOutput attention_output_{nullptr};
  std::shared_ptr<torch::nn::Module> intermediate_;  // holds "dense"
  Linear intermediate_dense_{nullptr};
  DebertaV2SelfOutput output_{nullptr};
};
TORCH_MODULE(DebertaV2Layer);

/// ConvLayer (encoder.conv, conv_kernel_size > 0): Conv1d over the encoder input, masked,
/// activation, LayerNorm with the first layer's output as residual, × mask.
class DebertaV2ConvLayerImpl : public torch::nn::Module {
 public:
  explicit DebertaV2ConvLayerImpl(const DebertaV2Config& config);
  /// input, residual [batch, seq, hidden], mask [batch, seq] → [batch, seq, hidden].
  torch::Tensor forward(const torch::Tensor& input,
                        const torch::Tensor& residual,
                        const torch::Tensor& mask);

 private:
  Activation act_;
  torch::nn::Conv1d conv_{nullptr};
  torch::nn::LayerNorm layer_norm_{nullptr};
  StableDropout dropout_{nullptr};
};
TORCH_MODULE(DebertaV2ConvLayer);

/// DebertaV2Encoder: the layers, rel_embeddings and its LayerNorm, the optional ConvLayer.
class DebertaV2EncoderImpl : public torch::nn::Module {
 public:
  DebertaV2EncoderImpl(const DebertaV2Config& config, const DebertaV2Options& options);
  /// embeddings [batch, seq, hidden], attention_mask [batch, seq] → [batch, seq, hidden]; with
  /// `first_token_only` the last layer computes the first token only → [batch, 1, hidden].
  torch::Tensor forward(const torch::Tensor& embeddings,
                        const torch::Tensor& attention_mask,
                        bool first_token_only = false);
  /// The relative-position index for a sequence length (on `device`).
  RelativeAttentionIndex relative_index(int64_t seq_len, const torch::Device& device) const;

 private:
  bool relative_attention_;
  int64_t position_buckets_;
  int64_t max_relative_positions_;
  int64_t span_;
  bool trim_relative_span_;
  torch::nn::ModuleList layers_{nullptr};
  torch::nn::Embedding rel_embeddings_{nullptr};
  torch::nn::LayerNorm layer_norm_{nullptr};
  DebertaV2ConvLayer conv_{nullptr};
};
TORCH_MODULE(DebertaV2Encoder);

/// DebertaV2Model: embeddings + encoder (the "deberta." prefix).
class DebertaV2ModelImpl : public torch::nn::Module {
 public:
  DebertaV2ModelImpl(const DebertaV2Config& config, const DebertaV2Options& options);
  /// Last hidden states [batch, seq, hidden]; [batch, 1, hidden] with `first_token_only`.
  torch::Tensor forward(const Batch& batch, bool first_token_only = false);
  /// As forward, with the word-embedding lookup replaced by `word_embeds` [batch, seq,
  /// embedding_size] (Hugging Face's inputs_embeds). batch.input_ids is not read (it may be
  /// undefined; if defined it must be [batch, seq]); the mask defaults to all ones.
  torch::Tensor forward_embeds(const torch::Tensor& word_embeds,
                               const Batch& batch,
                               bool first_token_only = false);
  /// embeddings.word_embeddings, [vocab_size, embedding_size].
  torch::nn::Embedding word_embeddings() const { return embeddings_->word_embeddings(); }

 private:
  // Checks the batch's mask and token types against `shape` [batch, seq] (`what` names the
  // input in errors) and the length against the absolute positions, then embeds and encodes.
  torch::Tensor embed_and_encode(const torch::Tensor& word_embeds,
                                 const Batch& batch,
                                 const std::string& what,
                                 bool first_token_only);

  int64_t vocab_size_;
  int64_t embedding_size_;
  int64_t type_vocab_size_;
  int64_t max_positions_;  // longest input with absolute positions; 0 = unlimited
  DebertaV2Embeddings embeddings_{nullptr};
  DebertaV2Encoder encoder_{nullptr};
};
TORCH_MODULE(DebertaV2Model);

/// DebertaV2ForSequenceClassification: deberta → ContextPooler (first token → dropout → dense →
/// pooler_hidden_act) → dropout (cls_dropout) → classifier.
class DebertaV2ClassifierImpl : public SequenceClassifierImpl {
 public:
  /// A model with Hugging Face's random initialisation (normal(0, initializer_range) weights,
  /// zero biases and padding row, LayerNorm ones/zeros).
  explicit DebertaV2ClassifierImpl(DebertaV2Config config, DebertaV2Options options = {});

  torch::Tensor encode(const Batch& batch) override;
  /// In eval mode the last layer runs for the first token only: the ContextPooler reads nothing
  /// else, so the logits are those of encode() up to float rounding, for about 1/12 less work
  /// (12 layers). In training mode all of encode(), so dropout draws its masks as before.
  torch::Tensor encode_for_head(const Batch& batch) override;
  torch::Tensor classify(const torch::Tensor& hidden) override;
  const ClassifierConfig& config() const override { return config_.base; }
  bool uses_token_type_ids() const override { return config_.type_vocab_size > 0; }
  int64_t max_input_length() const override { return model::max_input_length(config_); }
  const DebertaV2Config& deberta_config() const { return config_; }

 private:
  void init_weights();

  DebertaV2Config config_;
  Activation pooler_act_;
  DebertaV2Model deberta_{nullptr};
  std::shared_ptr<torch::nn::Module> pooler_;  // holds "dense"
  Linear pooler_dense_{nullptr};
  StableDropout pooler_dropout_{nullptr};
  StableDropout dropout_{nullptr};
  Linear classifier_{nullptr};
};

/// DebertaV2PreTrainedModel._init_weights (transformers 4.27) on every submodule of `module`:
/// Linear and Embedding weights ~ normal(0, initializer_range), Linear biases and Embedding
/// padding rows zero; LayerNorm keeps ones/zeros and Conv1d PyTorch's default initialisation.
void init_deberta_v2_weights(torch::nn::Module& module, double initializer_range);

/// Prints one warning naming `source` and the config keys DeBERTa-v2 ignored (nothing if none).
void log_ignored_config_keys(const DebertaV2Config& config, const std::string& source);

/// Parses `config` (config.json of a "deberta-v2" model; `source` names it in errors) and builds
/// a randomly initialised DebertaV2ForSequenceClassification; load weights with load_weights.
SequenceClassifier make_deberta_v2(const Json& config, const std::string& source);

}  // namespace cohex::model
