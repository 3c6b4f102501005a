#include "model/deberta_v2.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <variant>

#include "core/error.h"
#include "core/strings.h"

namespace cohex::model {

namespace {

// PretrainedConfig's own keys (transformers 4.27 configuration_utils.py) plus DeBERTa-v2's:
// present in config.json files, read by no part of the DeBERTa forward pass, accepted silently.
const std::set<std::string> kGenericConfigKeys = {
    "_commit_hash",
    "_name_or_path",
    "add_cross_attention",
    "architectures",
    "bad_words_ids",
    "begin_suppress_tokens",
    "bos_token_id",
    "chunk_size_feed_forward",
    "cross_attention_hidden_size",
    "decoder_start_token_id",
    "diversity_penalty",
    "do_sample",
    "early_stopping",
    "encoder_no_repeat_ngram_size",
    "eos_token_id",
    "exponential_decay_length_penalty",
    "finetuning_task",
    "forced_bos_token_id",
    "forced_eos_token_id",
    "gradient_checkpointing",
    "is_decoder",
    "is_encoder_decoder",
    "label2id",
    "length_penalty",
    "max_length",
    "min_length",
    "no_repeat_ngram_size",
    "num_beam_groups",
    "num_beams",
    "num_return_sequences",
    "output_attentions",
    "output_hidden_states",
    "output_scores",
    "prefix",
    "problem_type",
    "remove_invalid_values",
    "repetition_penalty",
    "return_dict",
    "return_dict_in_generate",
    "sep_token_id",
    "suppress_tokens",
    "task_specific_params",
    "temperature",
    "tf_legacy_loss",
    "tie_encoder_decoder",
    "tie_word_embeddings",
    "tokenizer_class",
    "top_k",
    "top_p",
    "torch_dtype",
    "torchscript",
    "transformers_version",
    "typical_p",
    "use_bfloat16",
    "use_cache",
};

void check(bool ok, const std::string& source, const std::string& key, const std::string& what) {
  if (!ok) throw UserError(source + ": key \"" + key + "\" " + what);
}

void check_dropout(double p, const std::string& source, const std::string& key) {
  check(p >= 0.0 && p < 1.0, source, key, "must be a dropout probability in [0, 1)");
}

// "a|b" → {"a", "b"}, lower-cased and stripped, as DebertaV2Config does for pos_att_type and
// DebertaV2Encoder for norm_rel_ebd.
std::vector<std::string> split_bar(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    size_t bar = s.find('|', start);
    out.push_back(lower(trim(s.substr(start, bar == std::string::npos ? bar : bar - start))));
    if (bar == std::string::npos) return out;
    start = bar + 1;
  }
}

// A config.json key read as a plain typed value into one member of DebertaV2Config.
struct ConfigField {
  const char* key;
  std::variant<int64_t DebertaV2Config::*,
               double DebertaV2Config::*,
               bool DebertaV2Config::*,
               std::string DebertaV2Config::*>
      member;
};

// The typed keys, in the order they are read (a type error names the first wrong one).
const ConfigField kConfigFields[] = {
    {"vocab_size", &DebertaV2Config::vocab_size},
    {"hidden_size", &DebertaV2Config::hidden_size},
    {"num_hidden_layers", &DebertaV2Config::num_hidden_layers},
    {"num_attention_heads", &DebertaV2Config::num_attention_heads},
    {"attention_head_size", &DebertaV2Config::attention_head_size},
    {"intermediate_size", &DebertaV2Config::intermediate_size},
    {"hidden_act", &DebertaV2Config::hidden_act},
    {"hidden_dropout_prob", &DebertaV2Config::hidden_dropout_prob},
    {"attention_probs_dropout_prob", &DebertaV2Config::attention_probs_dropout_prob},
    {"max_position_embeddings", &DebertaV2Config::max_position_embeddings},
    {"type_vocab_size", &DebertaV2Config::type_vocab_size},
    {"layer_norm_eps", &DebertaV2Config::layer_norm_eps},
    {"relative_attention", &DebertaV2Config::relative_attention},
    {"max_relative_positions", &DebertaV2Config::max_relative_positions},
    {"position_biased_input", &DebertaV2Config::position_biased_input},
    {"pooler_dropout", &DebertaV2Config::pooler_dropout},
    {"pooler_hidden_act", &DebertaV2Config::pooler_hidden_act},
    {"pooler_hidden_size", &DebertaV2Config::pooler_hidden_size},
    {"embedding_size", &DebertaV2Config::embedding_size},
    {"share_att_key", &DebertaV2Config::share_att_key},
    {"position_buckets", &DebertaV2Config::position_buckets},
    {"conv_kernel_size", &DebertaV2Config::conv_kernel_size},
    {"conv_groups", &DebertaV2Config::conv_groups},
    {"conv_act", &DebertaV2Config::conv_act},
};

// The keys read with rules of their own: by parse_classifier_config (model_type, id2label,
// num_labels, initializer_range) and below (null means "none" for pad_token_id and cls_dropout;
// pos_att_type and norm_rel_ebd are lists of modes; pruned_heads must be empty).
const char* const kOtherReadKeys[] = {"model_type",   "initializer_range", "id2label",
                                      "num_labels",   "pad_token_id",      "cls_dropout",
                                      "pos_att_type", "norm_rel_ebd",      "pruned_heads"};

void read_typed_fields(JsonFields& f, DebertaV2Config* c) {
  for (const ConfigField& field : kConfigFields) {
    std::visit([&](auto member) { f.get(field.key, &(c->*member)); }, field.member);
  }
}

// pad_token_id and cls_dropout, where null is a value of its own.
void read_nullable_fields(const Json& j, JsonFields& f, DebertaV2Config* c) {
  if (auto it = j.find("pad_token_id"); it != j.end() && it->is_null()) {
    c->pad_token_id.reset();  // nn.Embedding(padding_idx=None)
  } else {
    int64_t pad = 0;
    f.get("pad_token_id", &pad);
    c->pad_token_id = pad;
  }
  if (auto it = j.find("cls_dropout"); it != j.end() && !it->is_null()) {
    double p = 0;
    f.get("cls_dropout", &p);
    c->cls_dropout = p;
  }
}

// pos_att_type: a list, or (backwards compatibility) a "|"-separated string that
// DebertaV2Config lower-cases and strips; the modeling code tests `"c2p" in pos_att_type`.
void read_pos_att_type(const Json& j, const std::string& source, DebertaV2Config* c) {
  std::vector<std::string> pos_att_type;
  if (auto it = j.find("pos_att_type"); it != j.end() && !it->is_null()) {
    if (it->is_string()) {
      pos_att_type = split_bar(it->get<std::string>());
    } else if (it->is_array()) {
      for (const auto& e : *it) {
        check(e.is_string(), source, "pos_att_type", "must hold strings");
        pos_att_type.push_back(e.get<std::string>());
      }
    } else {
      throw UserError(source + ": key \"pos_att_type\" must be a list or a \"|\"-separated string");
    }
  }
  for (const auto& t : pos_att_type) {
    // "p2p" (original DeBERTa) is accepted and, as in Hugging Face, has no effect.
    check(t == "c2p" || t == "p2c" || t == "p2p", source, "pos_att_type",
          "has unsupported entry \"" + t + "\" (supported: c2p, p2c)");
    c->c2p = c->c2p || t == "c2p";
    c->p2c = c->p2c || t == "p2c";
  }
}

// norm_rel_ebd ("layer_norm" or "none", "|"-separated) and pruned_heads (only empty).
void read_encoder_options(const Json& j, const std::string& source, DebertaV2Config* c) {
  if (auto it = j.find("norm_rel_ebd"); it != j.end() && !it->is_null()) {
    check(it->is_string(), source, "norm_rel_ebd", "must be a string such as \"layer_norm\"");
    for (const auto& t : split_bar(it->get<std::string>())) {
      check(t == "layer_norm" || t == "none", source, "norm_rel_ebd",
            "has unsupported entry \"" + t + "\" (supported: layer_norm, none)");
      c->norm_rel_ebd_layer_norm = c->norm_rel_ebd_layer_norm || t == "layer_norm";
    }
  }
  if (auto it = j.find("pruned_heads"); it != j.end() && !it->is_null()) {
    // DebertaV2Model._prune_heads raises NotImplementedError.
    check(it->is_object() && it->empty(), source, "pruned_heads",
          "is not supported by DeBERTa (head pruning is not implemented)");
  }
}

// Every key neither read (kConfigFields, kOtherReadKeys) nor one of PretrainedConfig's generic
// keys is ignored, as Hugging Face ignores it, and listed.
std::vector<std::string> unread_keys(const Json& j) {
  static const std::set<std::string> kRead = [] {
    std::set<std::string> read(std::begin(kOtherReadKeys), std::end(kOtherReadKeys));
    for (const ConfigField& field : kConfigFields) read.insert(field.key);
    return read;
  }();
  std::vector<std::string> out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!kRead.count(it.key()) && !kGenericConfigKeys.count(it.key())) out.push_back(it.key());
  }
  return out;
}

// The most negative finite value of a floating dtype (torch.finfo(dtype).min), which XSoftmax
// writes into masked scores; -inf would make fully masked (padding) rows NaN.
double lowest_value(torch::ScalarType type) {
  switch (type) {
    case torch::kDouble:
      return std::numeric_limits<double>::lowest();
    case torch::kHalf:
      return -65504.0;
    case torch::kBFloat16:
      return static_cast<double>(std::numeric_limits<c10::BFloat16>::lowest());
    default:
      return std::numeric_limits<float>::lowest();
  }
}

torch::nn::LayerNorm make_layer_norm(const DebertaV2Config& c) {
  return torch::nn::LayerNorm(torch::nn::LayerNormOptions({c.hidden_size}).eps(c.layer_norm_eps));
}

}  // namespace

int64_t DebertaV2Config::head_size() const {
  return attention_head_size > 0 ? attention_head_size : hidden_size / num_attention_heads;
}

int64_t DebertaV2Config::resolved_max_relative_positions() const {
  return max_relative_positions < 1 ? max_position_embeddings : max_relative_positions;
}

int64_t DebertaV2Config::attention_span() const {
  return position_buckets > 0 ? position_buckets : resolved_max_relative_positions();
}

namespace {

// Sizes and probabilities in the ranges the reference accepts (or would not fail on in
// forward).
void check_sizes(const DebertaV2Config& c, const std::string& source) {
  check(c.vocab_size > 0, source, "vocab_size", "must be positive");
  check(c.hidden_size > 0, source, "hidden_size", "must be positive");
  check(c.num_hidden_layers >= 0, source, "num_hidden_layers", "must be >= 0");
  check(c.num_attention_heads > 0, source, "num_attention_heads", "must be positive");
  check(c.hidden_size % c.num_attention_heads == 0, source, "num_attention_heads",
        fmt::format("({}) must divide hidden_size ({})", c.num_attention_heads, c.hidden_size));
  check(c.attention_head_size >= 0 && c.head_size() * c.num_attention_heads == c.hidden_size,
        source, "attention_head_size",
        fmt::format("({}) times num_attention_heads ({}) must equal hidden_size ({})",
                    c.attention_head_size, c.num_attention_heads, c.hidden_size));
  check(c.intermediate_size > 0, source, "intermediate_size", "must be positive");
  check(c.max_position_embeddings > 0, source, "max_position_embeddings", "must be positive");
  check(c.type_vocab_size >= 0, source, "type_vocab_size", "must be >= 0");
  check(c.layer_norm_eps > 0, source, "layer_norm_eps", "must be positive");
  check(c.base.initializer_range >= 0, source, "initializer_range", "must be >= 0");
  check_dropout(c.hidden_dropout_prob, source, "hidden_dropout_prob");
  check_dropout(c.attention_probs_dropout_prob, source, "attention_probs_dropout_prob");
  check_dropout(c.pooler_dropout, source, "pooler_dropout");
  if (c.cls_dropout) check_dropout(*c.cls_dropout, source, "cls_dropout");
  if (c.pad_token_id) {
    check(*c.pad_token_id >= 0 && *c.pad_token_id < c.vocab_size, source, "pad_token_id",
          fmt::format("({}) must be in [0, vocab_size = {})", *c.pad_token_id, c.vocab_size));
  }
}

// The widths that default to hidden_size (0 in config.json) resolved, and the optional parts
// (embed_proj, the pooler, log buckets, the ConvLayer, the activations) checked to be ones this
// implementation reproduces.
void resolve_and_check_parts(DebertaV2Config* config, const std::string& source) {
  DebertaV2Config& c = *config;
  if (c.embedding_size == 0) c.embedding_size = c.hidden_size;
  check(c.embedding_size > 0, source, "embedding_size", "must be positive");
  if (c.pooler_hidden_size == 0) c.pooler_hidden_size = c.hidden_size;
  check(c.pooler_hidden_size == c.hidden_size, source, "pooler_hidden_size",
        fmt::format("({}) must equal hidden_size ({}): the pooler reads the first hidden state",
                    c.pooler_hidden_size, c.hidden_size));
  if (c.relative_attention && c.position_buckets > 0) {
    const int64_t mid = c.position_buckets / 2;
    check(mid > 0, source, "position_buckets", "must be at least 2 when positive");
    check(c.resolved_max_relative_positions() - 1 != mid, source, "max_relative_positions",
          "minus one must differ from position_buckets / 2 (log buckets divide by its log)");
  }
  if (c.conv_kernel_size > 0) {
    check(c.conv_kernel_size % 2 == 1, source, "conv_kernel_size",
          fmt::format("({}) must be odd: padding (k - 1) / 2 keeps the length only then",
                      c.conv_kernel_size));
    check(c.conv_groups > 0 && c.hidden_size % c.conv_groups == 0, source, "conv_groups",
          fmt::format("({}) must divide hidden_size ({})", c.conv_groups, c.hidden_size));
    make_activation(c.conv_act, source + ": key \"conv_act\"");
  }
  make_activation(c.hidden_act, source + ": key \"hidden_act\"");
  make_activation(c.pooler_hidden_act, source + ": key \"pooler_hidden_act\"");
}

}  // namespace

DebertaV2Config parse_deberta_v2_config(const Json& j, const std::string& source) {
  DebertaV2Config c;
  c.base = parse_classifier_config(j, source);  // model_type, id2label, initializer_range
  check(c.base.model_type == "deberta-v2", source, "model_type",
        "is \"" + c.base.model_type + "\"; expected \"deberta-v2\"");
  JsonFields f(j, source);
  read_typed_fields(f, &c);
  read_nullable_fields(j, f, &c);
  read_pos_att_type(j, source, &c);
  read_encoder_options(j, source, &c);
  c.ignored_keys = unread_keys(j);
  check_sizes(c, source);
  resolve_and_check_parts(&c, source);
  return c;
}

torch::Tensor make_log_bucket_position(const torch::Tensor& relative_pos,
                                       int64_t bucket_size,
                                       int64_t max_position) {
  // transformers 4.27 make_log_bucket_position, op for op in float32: the bucket of a distance
  // beyond mid is ceil(log(|d| / mid) / log((max_position - 1) / mid) × (mid − 1)) + mid.
  const torch::Tensor sign = torch::sign(relative_pos);
  const int64_t mid = bucket_size / 2;
  const torch::Tensor abs_pos =
      torch::where((relative_pos < mid) & (relative_pos > -mid),
                   torch::full({}, mid - 1, relative_pos.options()), torch::abs(relative_pos));
  const torch::Tensor log_base =
      torch::log(torch::full({}, static_cast<double>(max_position - 1) / static_cast<double>(mid),
                             torch::TensorOptions().dtype(torch::kFloat32)));
  const torch::Tensor ratio = abs_pos.to(torch::kFloat32) / static_cast<float>(mid);
  const torch::Tensor log_pos =
      torch::ceil(torch::log(ratio) / log_base * static_cast<float>(mid - 1)) +
      static_cast<float>(mid);
  return torch::where(abs_pos <= mid, relative_pos.to(torch::kFloat32), log_pos * sign);
}

torch::Tensor build_relative_position(int64_t query_size,
                                      int64_t key_size,
                                      int64_t bucket_size,
                                      int64_t max_position) {
  const torch::Tensor q_ids = torch::arange(query_size, torch::kInt64);
  const torch::Tensor k_ids = torch::arange(key_size, torch::kInt64);
  torch::Tensor rel = q_ids.unsqueeze(1) - k_ids.unsqueeze(0);  // [query, key]
  if (bucket_size > 0 && max_position > 0) {
    rel = make_log_bucket_position(rel, bucket_size, max_position);
  }
  return rel.to(torch::kInt64);
}

torch::Tensor StableDropoutImpl::forward(const torch::Tensor& x) {
  if (!is_training() || p_ <= 0.0) return x;
  return torch::dropout(x, p_, /*train=*/true);
}

// ---- Embeddings ----------------------------------------------------------------------------

DebertaV2EmbeddingsImpl::DebertaV2EmbeddingsImpl(const DebertaV2Config& c)
    : position_biased_input_(c.position_biased_input), type_vocab_size_(c.type_vocab_size) {
  auto word = torch::nn::EmbeddingOptions(c.vocab_size, c.embedding_size);
  if (c.pad_token_id) word.padding_idx(*c.pad_token_id);
  word_embeddings_ = register_module("word_embeddings", torch::nn::Embedding(word));
  if (position_biased_input_) {
    position_embeddings_ = register_module(
        "position_embeddings", torch::nn::Embedding(c.max_position_embeddings, c.embedding_size));
  }
  if (type_vocab_size_ > 0) {
    token_type_embeddings_ = register_module(
        "token_type_embeddings", torch::nn::Embedding(c.type_vocab_size, c.embedding_size));
  }
  if (c.embedding_size != c.hidden_size) {
    embed_proj_ = register_module(
        "embed_proj",
        Linear(torch::nn::LinearOptions(c.embedding_size, c.hidden_size).bias(false)));
  }
  layer_norm_ = register_module("LayerNorm", make_layer_norm(c));
  dropout_ = register_module("dropout", StableDropout(c.hidden_dropout_prob));
}

torch::Tensor DebertaV2EmbeddingsImpl::forward(const torch::Tensor& input_ids,
                                               const torch::Tensor& token_type_ids,
                                               const torch::Tensor& mask) {
  return forward_embeds(word_embeddings_(input_ids), token_type_ids, mask);
}

torch::Tensor DebertaV2EmbeddingsImpl::forward_embeds(const torch::Tensor& word_embeds,
                                                      const torch::Tensor& token_type_ids,
                                                      const torch::Tensor& mask) {
  // transformers 4.27 DebertaV2Embeddings.forward: with inputs_embeds only the lookup is
  // skipped; positions, token types (zeros when absent), embed_proj and LayerNorm follow alike.
  // (The reference adds in place into inputs_embeds; out of place here leaves the caller's
  // tensor untouched.)
  const auto ids = torch::TensorOptions().dtype(torch::kInt64).device(word_embeds.device());
  torch::Tensor x = word_embeds;  // [batch, seq, embedding]
  if (position_biased_input_) {
    x = x + position_embeddings_(torch::arange(word_embeds.size(1), ids).unsqueeze(0));
  }
  if (type_vocab_size_ > 0) {
    const torch::Tensor types = token_type_ids.defined()
                                    ? token_type_ids
                                    : torch::zeros(word_embeds.sizes().slice(0, 2), ids);
    x = x + token_type_embeddings_(types);
  }
  if (embed_proj_) x = embed_proj_(x);
  x = layer_norm_(x);
  // DebertaV2Embeddings: padding positions are zeroed after the LayerNorm.
  x = x * mask.unsqueeze(2).to(x.scalar_type());
  return dropout_(x);
}

// ---- Attention -----------------------------------------------------------------------------

DisentangledSelfAttentionImpl::DisentangledSelfAttentionImpl(const DebertaV2Config& c)
    : heads_(c.num_attention_heads),
      head_size_(c.head_size()),
      relative_attention_(c.relative_attention),
      share_att_key_(c.share_att_key),
      c2p_(c.c2p),
      p2c_(c.p2c),
      // torch.sqrt(torch.tensor(head_size, dtype=float) * scale_factor): float32 throughout.
      scale_(std::sqrt(static_cast<float>(c.head_size()) * static_cast<float>(c.scale_factor()))) {
  const int64_t all = heads_ * head_size_;
  query_proj_ = register_module("query_proj", Linear(c.hidden_size, all));
  key_proj_ = register_module("key_proj", Linear(c.hidden_size, all));
  value_proj_ = register_module("value_proj", Linear(c.hidden_size, all));
  if (relative_attention_) {
    pos_dropout_ = register_module("pos_dropout", StableDropout(c.hidden_dropout_prob));
    if (!share_att_key_) {
      if (c2p_) pos_key_proj_ = register_module("pos_key_proj", Linear(c.hidden_size, all));
      if (p2c_) {
        pos_query_proj_ = register_module("pos_query_proj", Linear(c.hidden_size, all));
      }
    }
  }
  dropout_ = register_module("dropout", StableDropout(c.attention_probs_dropout_prob));
}

torch::Tensor DisentangledSelfAttentionImpl::split_heads(const torch::Tensor& x) const {
  const torch::Tensor x3 = x.dim() == 2 ? x.unsqueeze(0) : x;
  return x3.view({x3.size(0), x3.size(1), heads_, head_size_}).permute({0, 2, 1, 3});
}

torch::Tensor DisentangledSelfAttentionImpl::forward(const torch::Tensor& hidden,
                                                     const torch::Tensor& mask,
                                                     const RelativeAttentionIndex& index,
                                                     const torch::Tensor& rel_embeddings,
                                                     bool first_query_only) {
  const int64_t batch = hidden.size(0);
  // The positions that attend: all, or the first only (keys and values are always all).
  const torch::Tensor queries = first_query_only ? hidden.narrow(/*dim=*/1, 0, 1) : hidden;
  const int64_t q_len = queries.size(1);
  const torch::Tensor query = split_heads(query_proj_(queries));  // [batch, heads, q, d]
  const torch::Tensor key = split_heads(key_proj_(hidden));       // [batch, heads, seq, d]
  const torch::Tensor value = split_heads(value_proj_(hidden));
  // The reference divides each term by the scale (q·(k/scale) + c2p/scale + p2c/scale); summing
  // the terms in place and dividing once is the same up to float rounding and makes one pass
  // over the [batch, heads, seq, seq] scores instead of five.
  torch::Tensor scores = torch::matmul(query, key.transpose(-1, -2));  // [b, h, q, k]
  if (relative_attention_) {
    add_relative_scores(scores, query, key, index, pos_dropout_(rel_embeddings));
  }
  scores.div_(scale_);
  // XSoftmax: masked scores get finfo.min, then masked probabilities are set to exactly 0 (a
  // padding query row, fully masked, becomes all zeros rather than uniform).
  const torch::Tensor masked =
      (first_query_only ? mask.narrow(/*dim=*/2, 0, 1) : mask).logical_not();  // [b, 1, q, k]
  torch::Tensor probs =
      torch::softmax(scores.masked_fill(masked, lowest_value(scores.scalar_type())),
                     /*dim=*/-1)
          .masked_fill(masked, 0.0);
  probs = dropout_(probs);
  const torch::Tensor context = torch::matmul(probs, value);  // [batch, heads, q, d]
  return context.permute({0, 2, 1, 3}).reshape({batch, q_len, heads_ * head_size_});
}

void DisentangledSelfAttentionImpl::add_relative_scores(torch::Tensor& scores,
                                                        const torch::Tensor& query,
                                                        const torch::Tensor& key,
                                                        const RelativeAttentionIndex& index,
                                                        const torch::Tensor& rel_embeddings) {
  // transformers 4.27 disentangled_attention_bias. rel_embeddings holds rows
  // [first_row, first_row + num_rows) of the table; the indices are shifted alike.
  const int64_t batch = query.size(0), rows = rel_embeddings.size(0);
  const int64_t q_len = query.size(2), seq = key.size(2);
  // One product per head with the batch folded into its rows, [heads, batch·seq, d] ×
  // [heads, d, rows]: the reference instead repeats the projected table for every batch item
  // (and a broadcasting matmul would expand it alike), measured 5× slower for DeBERTa-v3-base
  // at 8×128 on our 2-core machine.
  const auto per_head = [&](const torch::Tensor& x) {  // [b, h, s, d] → [h, b·s, d]
    return x.transpose(0, 1).reshape({heads_, batch * x.size(2), head_size_});
  };
  const auto per_item = [&](const torch::Tensor& x, int64_t len) {  // [h, b·len, rows] →
    return x.view({heads_, batch, len, rows}).transpose(0, 1);      // [b, h, len, rows] view
  };
  const auto table = [&](Linear& proj) {  // [rows, hidden] → [h, d, rows]
    return split_heads(proj(rel_embeddings)).squeeze(0).transpose(1, 2);
  };
  if (c2p_) {
    // content→position: query_i · pos_key[δ(i, j)], gathered from [b, h, q, rows] to the keys.
    const torch::Tensor c2p = per_item(
        torch::bmm(per_head(query), table(share_att_key_ ? key_proj_ : pos_key_proj_)), q_len);
    const torch::Tensor c2p_index = index.c2p.narrow(/*dim=*/0, 0, q_len);  // [q, seq]
    scores.add_(torch::gather(c2p, /*dim=*/-1, c2p_index.expand({batch, heads_, q_len, seq})));
  }
  if (p2c_) {
    // position→content: key_i · pos_query[δ'(i, j)], gathered, then transposed to [query, key].
    const torch::Tensor p2c = per_item(
        torch::bmm(per_head(key), table(share_att_key_ ? query_proj_ : pos_query_proj_)), seq);
    const torch::Tensor p2c_index = index.p2c.narrow(/*dim=*/1, 0, q_len);  // [seq, q]
    scores.add_(torch::gather(p2c, /*dim=*/-1, p2c_index.expand({batch, heads_, seq, q_len}))
                    .transpose(-1, -2));
  }
}

DebertaV2SelfOutputImpl::DebertaV2SelfOutputImpl(int64_t in_features, const DebertaV2Config& c) {
  dense_ = register_module("dense", Linear(in_features, c.hidden_size));
  layer_norm_ = register_module("LayerNorm", make_layer_norm(c));
  dropout_ = register_module("dropout", StableDropout(c.hidden_dropout_prob));
}

torch::Tensor DebertaV2SelfOutputImpl::forward(const torch::Tensor& x,
                                               const torch::Tensor& residual) {
  return layer_norm_(dropout_(dense_(x)) + residual);
}

DebertaV2LayerImpl::DebertaV2LayerImpl(const DebertaV2Config& c)
    : act_(make_activation(c.hidden_act, "hidden_act")) {
  attention_ = register_module("attention", std::make_shared<torch::nn::Module>());
  self_ = attention_->register_module("self", DisentangledSelfAttention(c));
  attention_output_ = attention_->register_module("output", DebertaV2SelfOutput(c.hidden_size, c));
  intermediate_ = register_module("intermediate", std::make_shared<torch::nn::Module>());
  intermediate_dense_ =
      intermediate_->register_module("dense", Linear(c.hidden_size, c.intermediate_size));
  output_ = register_module("output", DebertaV2SelfOutput(c.intermediate_size, c));
}

torch::Tensor DebertaV2LayerImpl::forward(const torch::Tensor& hidden,
                                          const torch::Tensor& mask,
                                          const RelativeAttentionIndex& index,
                                          const torch::Tensor& rel_embeddings,
                                          bool first_query_only) {
  const torch::Tensor residual = first_query_only ? hidden.narrow(/*dim=*/1, 0, 1) : hidden;
  const torch::Tensor attended =
      attention_output_(self_(hidden, mask, index, rel_embeddings, first_query_only), residual);
  const torch::Tensor inner = act_(intermediate_dense_(attended));
  return output_(inner, attended);
}

DebertaV2ConvLayerImpl::DebertaV2ConvLayerImpl(const DebertaV2Config& c)
    : act_(make_activation(c.conv_act, "conv_act")) {
  conv_ = register_module(
      "conv",
      torch::nn::Conv1d(torch::nn::Conv1dOptions(c.hidden_size, c.hidden_size, c.conv_kernel_size)
                            .padding((c.conv_kernel_size - 1) / 2)
                            .groups(c.conv_groups)));
  layer_norm_ = register_module("LayerNorm", make_layer_norm(c));
  dropout_ = register_module("dropout", StableDropout(c.hidden_dropout_prob));
}

torch::Tensor DebertaV2ConvLayerImpl::forward(const torch::Tensor& input,
                                              const torch::Tensor& residual,
                                              const torch::Tensor& mask) {
  // transformers 4.27 ConvLayer.forward.
  torch::Tensor out = conv_(input.permute({0, 2, 1}).contiguous()).permute({0, 2, 1});
  out = out.masked_fill((mask == 0).unsqueeze(-1), 0.0);
  out = act_(dropout_(out));
  const torch::Tensor normed = layer_norm_(residual + out);
  return normed * mask.unsqueeze(2).to(normed.scalar_type());
}

// ---- Encoder -------------------------------------------------------------------------------

DebertaV2EncoderImpl::DebertaV2EncoderImpl(const DebertaV2Config& c, const DebertaV2Options& o)
    : relative_attention_(c.relative_attention),
      position_buckets_(c.position_buckets),
      max_relative_positions_(c.resolved_max_relative_positions()),
      span_(c.attention_span()),
      trim_relative_span_(o.trim_relative_span) {
  layers_ = register_module("layer", torch::nn::ModuleList());
  for (int64_t i = 0; i < c.num_hidden_layers; ++i) layers_->push_back(DebertaV2Layer(c));
  if (relative_attention_) {
    rel_embeddings_ =
        register_module("rel_embeddings", torch::nn::Embedding(2 * span_, c.hidden_size));
  }
  if (c.norm_rel_ebd_layer_norm) layer_norm_ = register_module("LayerNorm", make_layer_norm(c));
  if (c.conv_kernel_size > 0) conv_ = register_module("conv", DebertaV2ConvLayer(c));
}

RelativeAttentionIndex DebertaV2EncoderImpl::relative_index(int64_t seq_len,
                                                            const torch::Device& device) const {
  // build_relative_position, then the clamps of disentangled_attention_bias:
  // c2p row = clamp(δ + span, 0, 2 span − 1), p2c row = clamp(−δ + span, 0, 2 span − 1).
  const torch::Tensor rel =
      build_relative_position(seq_len, seq_len, position_buckets_, max_relative_positions_);
  RelativeAttentionIndex index;
  index.c2p = torch::clamp(rel + span_, 0, 2 * span_ - 1);
  index.p2c = torch::clamp(-rel + span_, 0, 2 * span_ - 1);
  index.first_row = 0;
  index.num_rows = 2 * span_;
  if (trim_relative_span_) {
    // Only rows that some (i, j) of this length reads: every other row's projection would be
    // computed and never gathered. Rows are projected independently, so the result is the same.
    const int64_t lo = std::min(index.c2p.min().item<int64_t>(), index.p2c.min().item<int64_t>());
    const int64_t hi = std::max(index.c2p.max().item<int64_t>(), index.p2c.max().item<int64_t>());
    index.c2p = index.c2p - lo;
    index.p2c = index.p2c - lo;
    index.first_row = lo;
    index.num_rows = hi - lo + 1;
  }
  index.c2p = index.c2p.to(device);
  index.p2c = index.p2c.to(device);
  return index;
}

torch::Tensor DebertaV2EncoderImpl::forward(const torch::Tensor& embeddings,
                                            const torch::Tensor& attention_mask,
                                            bool first_token_only) {
  const int64_t seq = embeddings.size(1);
  // get_attention_mask: the outer product mask[b, i] × mask[b, j], [batch, 1, seq, seq].
  const torch::Tensor keep = attention_mask != 0;
  const torch::Tensor mask = keep.unsqueeze(1).unsqueeze(2) & keep.unsqueeze(1).unsqueeze(3);
  RelativeAttentionIndex index;
  torch::Tensor rel;
  if (relative_attention_) {
    index = relative_index(seq, embeddings.device());
    // get_rel_embedding: the table (here only its used rows), LayerNorm'ed row by row.
    rel = rel_embeddings_->weight.narrow(/*dim=*/0, index.first_row, index.num_rows);
    if (layer_norm_) rel = layer_norm_(rel);
  }
  torch::Tensor hidden = embeddings;
  const size_t n = layers_->size();
  for (size_t i = 0; i < n; ++i) {
    // The ConvLayer after layer 0 needs that layer's every row, so a 1-layer model with one
    // computes them all.
    const bool first_only = first_token_only && i + 1 == n && !(i == 0 && conv_);
    torch::Tensor out =
        layers_[i]->as<DebertaV2Layer>()->forward(hidden, mask, index, rel, first_only);
    if (i == 0 && conv_) out = conv_(embeddings, out, attention_mask);
    hidden = out;
  }
  return hidden;
}

// ---- Model and classifier ------------------------------------------------------------------

DebertaV2ModelImpl::DebertaV2ModelImpl(const DebertaV2Config& c, const DebertaV2Options& o)
    : vocab_size_(c.vocab_size),
      embedding_size_(c.embedding_size),
      type_vocab_size_(c.type_vocab_size),
      max_positions_(c.position_biased_input ? c.max_position_embeddings : 0) {
  embeddings_ = register_module("embeddings", DebertaV2Embeddings(c));
  encoder_ = register_module("encoder", DebertaV2Encoder(c, o));
}

torch::Tensor DebertaV2ModelImpl::forward(const Batch& batch, bool first_token_only) {
  const torch::Tensor& ids = batch.input_ids;
  if (!ids.defined() || ids.dim() != 2 || ids.scalar_type() != torch::kInt64) {
    throw UserError("DeBERTa-v2: input_ids must be an int64 tensor [batch, seq]");
  }
  if (ids.numel() > 0) {
    const int64_t lo = ids.min().item<int64_t>(), hi = ids.max().item<int64_t>();
    if (lo < 0 || hi >= vocab_size_) {
      throw UserError(fmt::format("DeBERTa-v2: token id {} is outside the vocabulary [0, {})",
                                  lo < 0 ? lo : hi, vocab_size_));
    }
  }
  return embed_and_encode(embeddings_->word_embeddings()(ids), batch, "input_ids",
                          first_token_only);
}

torch::Tensor DebertaV2ModelImpl::forward_embeds(const torch::Tensor& word_embeds,
                                                 const Batch& batch,
                                                 bool first_token_only) {
  if (!word_embeds.defined() || word_embeds.dim() != 3 ||
      !torch::isFloatingType(word_embeds.scalar_type()) || word_embeds.size(2) != embedding_size_) {
    throw UserError(fmt::format(
        "DeBERTa-v2: inputs_embeds must be a floating tensor [batch, seq, embedding_size = {}]",
        embedding_size_));
  }
  const torch::IntArrayRef shape = word_embeds.sizes().slice(0, 2);
  if (batch.input_ids.defined() && batch.input_ids.sizes() != shape) {
    throw UserError("DeBERTa-v2: input_ids must be [batch, seq] of inputs_embeds when given");
  }
  return embed_and_encode(word_embeds, batch, "inputs_embeds' [batch, seq]", first_token_only);
}

torch::Tensor DebertaV2ModelImpl::embed_and_encode(const torch::Tensor& word_embeds,
                                                   const Batch& batch,
                                                   const std::string& what,
                                                   bool first_token_only) {
  const torch::IntArrayRef shape = word_embeds.sizes().slice(0, 2);  // [batch, seq]
  if (max_positions_ > 0 && shape[1] > max_positions_) {
    throw UserError(fmt::format(
        "DeBERTa-v2: {} tokens exceed max_position_embeddings ({}); truncate with max_length",
        shape[1], max_positions_));
  }
  const torch::Tensor mask =
      batch.attention_mask.defined()
          ? batch.attention_mask
          : torch::ones(shape,
                        torch::TensorOptions().dtype(torch::kInt64).device(word_embeds.device()));
  if (mask.sizes() != shape) {
    throw UserError("DeBERTa-v2: attention_mask must have the shape of " + what);
  }
  if (batch.token_type_ids.defined() && batch.token_type_ids.sizes() != shape) {
    throw UserError("DeBERTa-v2: token_type_ids must have the shape of " + what);
  }
  if (type_vocab_size_ > 0 && batch.token_type_ids.defined() && mask.numel() > 0) {
    const int64_t lo = batch.token_type_ids.min().item<int64_t>();
    const int64_t hi = batch.token_type_ids.max().item<int64_t>();
    if (lo < 0 || hi >= type_vocab_size_) {
      throw UserError(fmt::format("DeBERTa-v2: token type {} is outside [0, type_vocab_size = {})",
                                  lo < 0 ? lo : hi, type_vocab_size_));
    }
  }
  return encoder_->forward(embeddings_->forward_embeds(word_embeds, batch.token_type_ids, mask),
                           mask, first_token_only);
}

DebertaV2ClassifierImpl::DebertaV2ClassifierImpl(DebertaV2Config config, DebertaV2Options options)
    : config_(std::move(config)),
      pooler_act_(make_activation(config_.pooler_hidden_act, "pooler_hidden_act")) {
  deberta_ = register_module("deberta", DebertaV2Model(config_, options));
  pooler_ = register_module("pooler", std::make_shared<torch::nn::Module>());
  pooler_dense_ = pooler_->register_module(
      "dense", Linear(config_.pooler_hidden_size, config_.pooler_hidden_size));
  pooler_dropout_ = pooler_->register_module("dropout", StableDropout(config_.pooler_dropout));
  classifier_ = register_module("classifier", Linear(config_.hidden_size, config_.num_labels()));
  dropout_ = register_module(
      "dropout", StableDropout(config_.cls_dropout.value_or(config_.hidden_dropout_prob)));
  init_weights();
}

void DebertaV2ClassifierImpl::init_weights() {
  init_deberta_v2_weights(*this, config_.base.initializer_range);
}

void init_deberta_v2_weights(torch::nn::Module& module, double initializer_range) {
  // The Linear/Embedding rule of DebertaV2PreTrainedModel._init_weights (see the header).
  torch::NoGradGuard no_grad;
  for (const auto& m : module.modules(/*include_self=*/false)) {
    if (auto* linear = m->as<torch::nn::Linear>()) {
      linear->weight.normal_(0.0, initializer_range);
      if (linear->bias.defined()) linear->bias.zero_();
    } else if (auto* embedding = m->as<torch::nn::Embedding>()) {
      embedding->weight.normal_(0.0, initializer_range);
      if (auto pad = embedding->options.padding_idx()) embedding->weight[*pad].zero_();
    }
  }
}

torch::Tensor DebertaV2ClassifierImpl::encode(const Batch& batch) { return deberta_(batch); }

torch::Tensor DebertaV2ClassifierImpl::encode_for_head(const Batch& batch) {
  return deberta_->forward(batch, /*first_token_only=*/!is_training());
}

torch::Tensor DebertaV2ClassifierImpl::classify(const torch::Tensor& hidden) {
  // ContextPooler: the first token's hidden state → dropout → dense → pooler_hidden_act.
  const torch::Tensor context = pooler_dropout_(hidden.select(/*dim=*/1, /*index=*/0));
  const torch::Tensor pooled = pooler_act_(pooler_dense_(context));
  return classifier_(dropout_(pooled));  // [batch, num_labels]
}

void log_ignored_config_keys(const DebertaV2Config& config, const std::string& source) {
  if (config.ignored_keys.empty()) return;
  fmt::print(stderr, "cohex: warning: {}: config keys not used by DeBERTa-v2, ignored: {}\n",
             source, fmt::join(config.ignored_keys, ", "));
}

int64_t max_input_length(const DebertaV2Config& c) {
  return c.position_biased_input ? c.max_position_embeddings : 0;
}

SequenceClassifier make_deberta_v2(const Json& config, const std::string& source) {
  DebertaV2Config parsed = parse_deberta_v2_config(config, source);
  log_ignored_config_keys(parsed, source);
  return std::make_shared<DebertaV2ClassifierImpl>(std::move(parsed));
}

}  // namespace cohex::model
