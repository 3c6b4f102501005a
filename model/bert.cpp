#include "model/bert.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace cohex::model {
namespace nn = torch::nn;

namespace {

// BertSelfAttention: scaled dot-product attention over `num_attention_heads` heads.
class BertSelfAttentionImpl : public nn::Module {
 public:
  explicit BertSelfAttentionImpl(const BertConfig& c)
      : heads_(c.num_attention_heads), head_dim_(c.hidden_size / c.num_attention_heads) {
    query_ = register_module("query", Linear(c.hidden_size, c.hidden_size));
    key_ = register_module("key", Linear(c.hidden_size, c.hidden_size));
    value_ = register_module("value", Linear(c.hidden_size, c.hidden_size));
    dropout_ = register_module("dropout", nn::Dropout(c.attention_probs_dropout_prob));
  }

  // x [batch, seq, hidden], mask_bias [batch, 1, 1, seq] (0 or the dtype's lowest value) →
  // [batch, q, hidden]: q = seq, or 1 when only the first token attends (`first_query_only`;
  // keys and values are still every token).
  torch::Tensor forward(const torch::Tensor& x,
                        const torch::Tensor& mask_bias,
                        bool first_query_only = false) {
    const auto batch = x.size(0);
    const torch::Tensor queries = first_query_only ? x.narrow(/*dim=*/1, 0, 1) : x;
    const auto q_len = queries.size(1);
    auto heads = [&](const torch::Tensor& t) {  // [batch, heads, len, head_dim]
      return t.view({batch, t.size(1), heads_, head_dim_}).permute({0, 2, 1, 3});
    };
    auto q = heads(query_(queries)), k = heads(key_(x)), v = heads(value_(x));
    auto scores = torch::matmul(q, k.transpose(-1, -2)) / std::sqrt(static_cast<double>(head_dim_));
    auto probs = dropout_(torch::softmax(scores + mask_bias, /*dim=*/-1));
    auto context = torch::matmul(probs, v).permute({0, 2, 1, 3}).contiguous();
    return context.view({batch, q_len, heads_ * head_dim_});
  }

 private:
  int64_t heads_, head_dim_;
  Linear query_{nullptr}, key_{nullptr}, value_{nullptr};
  nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(BertSelfAttention);

// BertSelfOutput / BertOutput: dense, dropout, residual, LayerNorm (post-LN).
class BertResidualImpl : public nn::Module {
 public:
  BertResidualImpl(int64_t in, const BertConfig& c) {
    dense_ = register_module("dense", Linear(in, c.hidden_size));
    norm_ = register_module(
        "LayerNorm", nn::LayerNorm(nn::LayerNormOptions({c.hidden_size}).eps(c.layer_norm_eps)));
    dropout_ = register_module("dropout", nn::Dropout(c.hidden_dropout_prob));
  }

  torch::Tensor forward(const torch::Tensor& h, const torch::Tensor& input) {
    return norm_(dropout_(dense_(h)) + input);
  }

 private:
  Linear dense_{nullptr};
  nn::LayerNorm norm_{nullptr};
  nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(BertResidual);

// BertAttention: "self" and "output".
class BertAttentionImpl : public nn::Module {
 public:
  explicit BertAttentionImpl(const BertConfig& c) {
    self_ = register_module("self", BertSelfAttention(c));
    output_ = register_module("output", BertResidual(c.hidden_size, c));
  }
  torch::Tensor forward(const torch::Tensor& x,
                        const torch::Tensor& mask_bias,
                        bool first_query_only = false) {
    const torch::Tensor residual = first_query_only ? x.narrow(/*dim=*/1, 0, 1) : x;
    return output_(self_(x, mask_bias, first_query_only), residual);
  }

 private:
  BertSelfAttention self_{nullptr};
  BertResidual output_{nullptr};
};
TORCH_MODULE(BertAttention);

// BertIntermediate: dense + activation.
class BertIntermediateImpl : public nn::Module {
 public:
  explicit BertIntermediateImpl(const BertConfig& c)
      : act_(make_activation(c.hidden_act, "config.json: hidden_act")) {
    dense_ = register_module("dense", Linear(c.hidden_size, c.intermediate_size));
  }
  torch::Tensor forward(const torch::Tensor& x) { return act_(dense_(x)); }

 private:
  Activation act_;
  Linear dense_{nullptr};
};
TORCH_MODULE(BertIntermediate);

// BertLayer: attention, then the feed-forward block.
class BertLayerImpl : public nn::Module {
 public:
  explicit BertLayerImpl(const BertConfig& c) {
    attention_ = register_module("attention", BertAttention(c));
    intermediate_ = register_module("intermediate", BertIntermediate(c));
    output_ = register_module("output", BertResidual(c.intermediate_size, c));
  }
  // [batch, seq, hidden] → [batch, seq, hidden], or [batch, 1, hidden] (the first token's
  // output only) with `first_query_only`.
  torch::Tensor forward(const torch::Tensor& x,
                        const torch::Tensor& mask_bias,
                        bool first_query_only = false) {
    auto a = attention_(x, mask_bias, first_query_only);
    return output_(intermediate_(a), a);
  }

 private:
  BertAttention attention_{nullptr};
  BertIntermediate intermediate_{nullptr};
  BertResidual output_{nullptr};
};
TORCH_MODULE(BertLayer);

// The "bert" container: embeddings, encoder, pooler.dense.
class BertBodyImpl : public nn::Module {
 public:
  explicit BertBodyImpl(const BertConfig& c) {
    embeddings = register_module("embeddings", BertEmbeddings(c));
    encoder = register_module("encoder", BertEncoder(c));
    auto pooler = register_module("pooler", std::make_shared<nn::Module>("BertPooler"));
    dense = pooler->register_module("dense", Linear(c.hidden_size, c.hidden_size));
  }
  BertEmbeddings embeddings{nullptr};
  BertEncoder encoder{nullptr};
  Linear dense{nullptr};
};
TORCH_MODULE(BertBody);

int64_t get_int(JsonFields& f, const char* key, int64_t fallback) {
  int64_t v = fallback;
  f.get(key, &v);
  return v;
}

}  // namespace

BertConfig parse_bert_config(const Json& json, const std::string& source, bool roberta) {
  BertConfig c;
  c.common = parse_classifier_config(json, source);
  c.roberta = roberta;
  if (roberta) {
    c.vocab_size = 50265;
    c.pad_token_id = 1;
  }
  JsonFields f(json, source);
  c.vocab_size = get_int(f, "vocab_size", c.vocab_size);
  c.hidden_size = get_int(f, "hidden_size", c.hidden_size);
  c.num_hidden_layers = get_int(f, "num_hidden_layers", c.num_hidden_layers);
  c.num_attention_heads = get_int(f, "num_attention_heads", c.num_attention_heads);
  c.intermediate_size = get_int(f, "intermediate_size", c.intermediate_size);
  c.max_position_embeddings = get_int(f, "max_position_embeddings", c.max_position_embeddings);
  c.type_vocab_size = get_int(f, "type_vocab_size", c.type_vocab_size);
  c.pad_token_id = get_int(f, "pad_token_id", c.pad_token_id);
  f.get("hidden_act", &c.hidden_act);
  f.get("hidden_dropout_prob", &c.hidden_dropout_prob);
  f.get("attention_probs_dropout_prob", &c.attention_probs_dropout_prob);
  f.get("layer_norm_eps", &c.layer_norm_eps);
  double classifier_dropout = -1;
  f.get("classifier_dropout", &classifier_dropout);
  if (classifier_dropout >= 0) c.classifier_dropout = classifier_dropout;

  std::string position_type = "absolute";
  f.get("position_embedding_type", &position_type);
  if (position_type != "absolute") {
    throw UserError(source + ": position_embedding_type \"" + position_type +
                    "\" is not supported (only \"absolute\")");
  }
  for (const char* key : {"is_decoder", "add_cross_attention"}) {
    bool on = false;
    f.get(key, &on);
    if (on) throw UserError(source + ": " + key + " true is not supported (encoders only)");
  }
  for (auto [key, v] : {std::pair<const char*, int64_t>{"vocab_size", c.vocab_size},
                        {"hidden_size", c.hidden_size},
                        {"num_hidden_layers", c.num_hidden_layers},
                        {"num_attention_heads", c.num_attention_heads},
                        {"intermediate_size", c.intermediate_size},
                        {"max_position_embeddings", c.max_position_embeddings},
                        {"type_vocab_size", c.type_vocab_size}}) {
    if (v < 1) throw UserError(source + ": " + key + " must be positive");
  }
  if (c.hidden_size % c.num_attention_heads != 0) {
    throw UserError(source + ": hidden_size " + std::to_string(c.hidden_size) +
                    " is not a multiple of num_attention_heads " +
                    std::to_string(c.num_attention_heads));
  }
  if (c.pad_token_id < 0 || c.pad_token_id >= c.vocab_size) {
    throw UserError(source + ": pad_token_id " + std::to_string(c.pad_token_id) +
                    " is outside the vocabulary");
  }
  make_activation(c.hidden_act, source + ": hidden_act");  // refuse unknown names early
  return c;
}

BertEmbeddingsImpl::BertEmbeddingsImpl(const BertConfig& c) {
  word_embeddings = register_module(
      "word_embeddings",
      nn::Embedding(nn::EmbeddingOptions(c.vocab_size, c.hidden_size).padding_idx(c.pad_token_id)));
  // RoBERTa's position embeddings carry padding_idx too (RobertaEmbeddings).
  auto pos = nn::EmbeddingOptions(c.max_position_embeddings, c.hidden_size);
  if (c.roberta && c.pad_token_id < c.max_position_embeddings) {
    pos.padding_idx(c.pad_token_id);
  }
  position_embeddings = register_module("position_embeddings", nn::Embedding(pos));
  token_type_embeddings =
      register_module("token_type_embeddings", nn::Embedding(c.type_vocab_size, c.hidden_size));
  layer_norm = register_module(
      "LayerNorm", nn::LayerNorm(nn::LayerNormOptions({c.hidden_size}).eps(c.layer_norm_eps)));
  dropout = register_module("dropout", nn::Dropout(c.hidden_dropout_prob));
}

torch::Tensor BertEmbeddingsImpl::forward(const torch::Tensor& input_ids,
                                          const torch::Tensor& token_type_ids,
                                          const torch::Tensor& position_ids) {
  auto x = word_embeddings(input_ids) + token_type_embeddings(token_type_ids) +
           position_embeddings(position_ids);
  return dropout(layer_norm(x));
}

BertEncoderImpl::BertEncoderImpl(const BertConfig& c) {
  layers_ = register_module("layer", nn::ModuleList());
  for (int64_t i = 0; i < c.num_hidden_layers; ++i) layers_->push_back(BertLayer(c));
}

torch::Tensor BertEncoderImpl::forward(torch::Tensor hidden,
                                       const torch::Tensor& attention_mask,
                                       bool first_token_only) {
  // get_extended_attention_mask: (1 - mask) * finfo(dtype).min, broadcast over heads and
  // query positions: [batch, 1, 1, seq].
  auto mask = attention_mask.to(hidden.scalar_type());
  auto bias = (1.0 - mask).unsqueeze(1).unsqueeze(2) * (hidden.scalar_type() == torch::kFloat64
                                                            ? std::numeric_limits<double>::lowest()
                                                            : std::numeric_limits<float>::lowest());
  const size_t n = layers_->size();
  for (size_t i = 0; i < n; ++i) {
    hidden = layers_[i]->as<BertLayerImpl>()->forward(hidden, bias, first_token_only && i + 1 == n);
  }
  return hidden;
}

void init_bert_weights(nn::Module& module, double std) {
  torch::NoGradGuard no_grad;
  module.apply([std](nn::Module& m) {
    if (auto* linear = dynamic_cast<nn::LinearImpl*>(&m)) {
      linear->weight.normal_(0.0, std);
      if (linear->bias.defined()) linear->bias.zero_();
    } else if (auto* emb = dynamic_cast<nn::EmbeddingImpl*>(&m)) {
      emb->weight.normal_(0.0, std);
      if (auto pad = emb->options.padding_idx()) emb->weight[*pad].zero_();
    } else if (auto* norm = dynamic_cast<nn::LayerNormImpl*>(&m)) {
      norm->weight.fill_(1.0);
      norm->bias.zero_();
    }
  });
}

BertForSequenceClassificationImpl::BertForSequenceClassificationImpl(BertConfig config)
    : config_(std::move(config)) {
  auto body = register_module("bert", BertBody(config_));
  embeddings_ = body->embeddings;
  encoder_ = body->encoder;
  pooler_ = body->dense;
  dropout_ = register_module(
      "dropout", nn::Dropout(config_.classifier_dropout.value_or(config_.hidden_dropout_prob)));
  classifier_ = register_module(
      "classifier",
      Linear(config_.hidden_size, static_cast<int64_t>(config_.common.id2label.size())));
  init_bert_weights(*this, config_.common.initializer_range);
}

torch::Tensor BertForSequenceClassificationImpl::encode(const Batch& batch) {
  return run(batch, /*first_token_only=*/false);
}

torch::Tensor BertForSequenceClassificationImpl::encode_for_head(const Batch& batch) {
  return run(batch, /*first_token_only=*/!is_training());
}

torch::Tensor BertForSequenceClassificationImpl::run(const Batch& batch, bool first_token_only) {
  const auto& ids = batch.input_ids;  // [batch, seq]
  const int64_t seq = ids.size(1);
  if (seq > config_.max_position_embeddings) {
    throw UserError("input of " + std::to_string(seq) + " tokens exceeds max_position_embeddings " +
                    std::to_string(config_.max_position_embeddings) +
                    " (use a smaller max length)");
  }
  auto types = batch.token_type_ids.defined() ? batch.token_type_ids : torch::zeros_like(ids);
  if (types.numel() > 0 && types.max().item<int64_t>() >= config_.type_vocab_size) {
    throw UserError("token_type_ids reach " + std::to_string(types.max().item<int64_t>()) +
                    " but type_vocab_size is " + std::to_string(config_.type_vocab_size));
  }
  auto positions = torch::arange(seq, ids.options()).unsqueeze(0).expand_as(ids);
  auto mask = batch.attention_mask.defined() ? batch.attention_mask : torch::ones_like(ids);
  return encoder_->forward(embeddings_(ids, types, positions), mask, first_token_only);
}

torch::Tensor BertForSequenceClassificationImpl::classify(const torch::Tensor& hidden) {
  // BertPooler: dense + tanh on the first token; then dropout and the classifier.
  auto pooled = torch::tanh(pooler_(hidden.select(/*dim=*/1, /*index=*/0)));
  return classifier_(dropout_(pooled));
}

int64_t max_input_length(const BertConfig& c) {
  return c.roberta ? c.max_position_embeddings - c.pad_token_id - 1 : c.max_position_embeddings;
}

SequenceClassifier make_bert(const Json& config, const std::string& source) {
  return std::make_shared<BertForSequenceClassificationImpl>(parse_bert_config(config, source));
}

}  // namespace cohex::model
