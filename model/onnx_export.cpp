#include "model/onnx_export.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "core/error.h"
#include "core/file_util.h"
#include "core/run_info.h"
#include "model/bert.h"
#include "model/deberta_v2.h"
#include "model/onnx_proto.h"
#include "model/roberta.h"

namespace cohex::model {

namespace {
using onnx::Attribute;
using onnx::Dim;
using onnx::ElemType;

// protobuf's limit on one message; beyond it weights would need ONNX's external data files.
constexpr uint64_t kMaxProtoBytes = 2000000000ull;
constexpr float kLowest = std::numeric_limits<float>::lowest();  // torch.finfo(float32).min

// The graph under construction with the model's weights: helpers that add the node groups the
// three architectures share (Linear, LayerNorm, activations, attention heads).
class Exporter {
 public:
  Exporter(const torch::nn::Module& model, bool fp16) : fp16_(fp16) {
    for (const auto& p : model.named_parameters()) params_[p.key()] = p.value();
  }

  onnx::GraphBuilder& g() { return g_; }

  bool has(const std::string& key) const { return params_.count(key) > 0; }

  // The parameter `key` as an initializer of the same name and shape (added once): float32,
  // or float16 followed by a Cast to float32 (which ONNX Runtime folds at load time).
  std::string weight(const std::string& key) {
    auto it = params_.find(key);
    if (it == params_.end()) {
      throw std::invalid_argument("ONNX export: the model has no parameter " + key);
    }
    auto [pos, fresh] = added_.emplace(key, key);
    if (fresh) {
      const torch::Tensor w = it->second.detach();
      g_.initializer(key, w.to(fp16_ ? torch::kFloat16 : torch::kFloat32));
      if (fp16_) pos->second = cast(key, ElemType::kFloat);
    }
    return pos->second;
  }

  // nn.Linear `prefix` on x [..., in] → [..., out]: x · weightᵀ (+ bias).
  std::string linear(const std::string& x, const std::string& prefix) {
    const std::string wt =
        g_.add("Transpose", {weight(prefix + ".weight")}, {Attribute::of_ints("perm", {1, 0})});
    std::string y = g_.add("MatMul", {x, wt});
    if (has(prefix + ".bias")) y = g_.add("Add", {y, weight(prefix + ".bias")});
    return y;
  }

  // nn.LayerNorm `prefix` over the last axis.
  std::string layer_norm(const std::string& x, const std::string& prefix, double eps) {
    return g_.add("LayerNormalization", {x, weight(prefix + ".weight"), weight(prefix + ".bias")},
                  {Attribute::of_int("axis", -1), Attribute::of_float("epsilon", float(eps))});
  }

  // Hugging Face's ACT2FN[name] (model/activation.h) in ONNX ops.
  std::string activation(const std::string& x, const std::string& name) {
    if (name == "gelu") {  // erf form: x · ½ · (1 + erf(x / √2))
      const std::string e = g_.add("Erf", {g_.add("Mul", {x, g_.float_scalar(M_SQRT1_2)})});
      return g_.add("Mul", {g_.add("Mul", {x, g_.float_scalar(0.5f)}),
                            g_.add("Add", {e, g_.float_scalar(1.0f)})});
    }
    if (name == "gelu_new" || name == "gelu_pytorch_tanh" || name == "gelu_fast" ||
        name == "gelu_accurate") {
      // ½x(1 + tanh(√(2/π)(x + 0.044715x³))); gelu_fast and gelu_accurate are this formula
      // rearranged, equal up to float rounding.
      const std::string cube = g_.add("Mul", {g_.add("Mul", {x, x}), x});
      const std::string inner =
          g_.add("Add", {x, g_.add("Mul", {cube, g_.float_scalar(0.044715f)})});
      const std::string t =
          g_.add("Tanh", {g_.add("Mul", {inner, g_.float_scalar(std::sqrt(2.0 / M_PI))})});
      return g_.add("Mul", {g_.add("Mul", {x, g_.float_scalar(0.5f)}),
                            g_.add("Add", {t, g_.float_scalar(1.0f)})});
    }
    if (name == "relu") return g_.add("Relu", {x});
    if (name == "tanh") return g_.add("Tanh", {x});
    if (name == "sigmoid") return g_.add("Sigmoid", {x});
    if (name == "silu" || name == "swish") return g_.add("Mul", {x, g_.add("Sigmoid", {x})});
    if (name == "linear") return x;
    throw UserError("ONNX export: activation \"" + name +
                    "\" is not supported (gelu, gelu_new, gelu_pytorch_tanh, gelu_fast, "
                    "gelu_accurate, relu, tanh, sigmoid, silu, swish, linear)");
  }

  // [batch, len, heads·d] → [batch, heads, len, d].
  std::string split_heads(const std::string& x, int64_t heads, int64_t d) {
    return g_.add("Transpose", {g_.add("Reshape", {x, g_.int64s({0, 0, heads, d})})},
                  {Attribute::of_ints("perm", {0, 2, 1, 3})});
  }

  // [batch, heads, len, d] → [batch, len, heads·d].
  std::string merge_heads(const std::string& x) {
    return g_.add("Reshape", {g_.add("Transpose", {x}, {Attribute::of_ints("perm", {0, 2, 1, 3})}),
                              g_.int64s({0, 0, -1})});
  }

  // x[begin:end] along `axis`.
  std::string slice(const std::string& x, int64_t axis, int64_t begin, int64_t end) {
    return g_.add("Slice", {x, g_.int64s({begin}), g_.int64s({end}), g_.int64s({axis})});
  }

  // The last two axes swapped (a 4-d tensor).
  std::string transpose_last(const std::string& x) {
    return g_.add("Transpose", {x}, {Attribute::of_ints("perm", {0, 1, 3, 2})});
  }

  // The first token's row: [batch, seq, hidden] → [batch, hidden].
  std::string first_row(const std::string& x) {
    return g_.add("Gather", {x, g_.int64s({0}, /*scalar=*/true)}, {Attribute::of_int("axis", 1)});
  }

  std::string unsqueeze(const std::string& x, const std::vector<int64_t>& axes) {
    return g_.add("Unsqueeze", {x, g_.int64s(axes)});
  }

  std::string cast(const std::string& x, ElemType to) {
    return g_.add("Cast", {x}, {Attribute::of_int("to", static_cast<int>(to))});
  }

  // arange(seq) of input_ids' length, int64 [seq].
  std::string positions(const std::string& ids) {
    const std::string seq = g_.add("Gather", {g_.add("Shape", {ids}), g_.int64s({1}, true)},
                                   {Attribute::of_int("axis", 0)});
    return g_.add("Range", {g_.int64s({0}, true), seq, g_.int64s({1}, true)});
  }

 private:
  onnx::GraphBuilder g_;
  std::map<std::string, torch::Tensor> params_;
  bool fp16_;
  std::map<std::string, std::string> added_;  // parameter key → the float32 value's name
};

const std::vector<Dim> kTokenDims = {{-1, "batch"}, {-1, "sequence"}};

// The rest of a post-LayerNorm layer `p` after the attention context [batch, q, hidden]: the
// attention output (dense, + residual, LayerNorm), then the feed-forward block (intermediate
// dense, activation, output dense, + residual, LayerNorm). BERT's and DeBERTa's key names agree.
std::string layer_tail(Exporter& e,
                       const std::string& p,
                       const std::string& context,
                       const std::string& residual,
                       const std::string& act,
                       double eps) {
  auto& g = e.g();
  const std::string attended =
      e.layer_norm(g.add("Add", {e.linear(context, p + "attention.output.dense"), residual}),
                   p + "attention.output.LayerNorm", eps);
  const std::string inner = e.activation(e.linear(attended, p + "intermediate.dense"), act);
  return e.layer_norm(g.add("Add", {e.linear(inner, p + "output.dense"), attended}),
                      p + "output.LayerNorm", eps);
}

// ---- BERT and RoBERTa ----------------------------------------------------------------------

// BertAttention + BertIntermediate + BertOutput of layer `p` ("bert.encoder.layer.N.").
std::string bert_layer(Exporter& e,
                       const BertConfig& c,
                       const std::string& p,
                       const std::string& x,
                       const std::string& mask_bias,
                       bool first_query_only) {
  auto& g = e.g();
  const int64_t d = c.hidden_size / c.num_attention_heads;
  const std::string queries = first_query_only ? e.slice(x, 1, 0, 1) : x;
  const std::string q =
      e.split_heads(e.linear(queries, p + "attention.self.query"), c.num_attention_heads, d);
  const std::string k =
      e.split_heads(e.linear(x, p + "attention.self.key"), c.num_attention_heads, d);
  const std::string v =
      e.split_heads(e.linear(x, p + "attention.self.value"), c.num_attention_heads, d);
  const std::string scores =
      g.add("Div", {g.add("MatMul", {q, e.transpose_last(k)}),
                    g.float_scalar(static_cast<float>(std::sqrt(static_cast<double>(d))))});
  const std::string probs =
      g.add("Softmax", {g.add("Add", {scores, mask_bias})}, {Attribute::of_int("axis", -1)});
  return layer_tail(e, p, e.merge_heads(g.add("MatMul", {probs, v})), queries, c.hidden_act,
                    c.layer_norm_eps);
}

// BertEmbeddings + BertEncoder under `prefix` ("bert" / "roberta"): the last hidden states,
// [batch, 1, hidden] (the first token; the last layer computes no other).
std::string bert_body(Exporter& e,
                      const BertConfig& c,
                      const std::string& prefix,
                      const std::string& types,
                      const std::string& position_ids) {
  auto& g = e.g();
  const std::string emb = prefix + ".embeddings.";
  std::string x =
      g.add("Add", {g.add("Gather", {e.weight(emb + "word_embeddings.weight"), "input_ids"}),
                    g.add("Gather", {e.weight(emb + "token_type_embeddings.weight"), types})});
  x = g.add("Add",
            {x, g.add("Gather", {e.weight(emb + "position_embeddings.weight"), position_ids})});
  x = e.layer_norm(x, emb + "LayerNorm", c.layer_norm_eps);
  // get_extended_attention_mask: (1 − mask) · finfo(float32).min, [batch, 1, 1, seq].
  const std::string bias = e.unsqueeze(
      g.add("Mul",
            {g.add("Sub", {g.float_scalar(1.0f), e.cast("attention_mask", ElemType::kFloat)}),
             g.float_scalar(kLowest)}),
      {1, 2});
  for (int64_t i = 0; i < c.num_hidden_layers; ++i) {
    x = bert_layer(e, c, fmt::format("{}.encoder.layer.{}.", prefix, i), x, bias,
                   i + 1 == c.num_hidden_layers);
  }
  return x;
}

std::string bert_logits(Exporter& e, const BertConfig& c) {
  auto& g = e.g();
  const std::string positions = e.unsqueeze(e.positions("input_ids"), {0});
  const std::string x = bert_body(e, c, "bert", "token_type_ids", positions);
  // BertPooler (dense + tanh on [CLS]), then the classifier.
  const std::string pooled = g.add("Tanh", {e.linear(e.first_row(x), "bert.pooler.dense")});
  return e.linear(pooled, "classifier");
}

std::string roberta_logits(Exporter& e, const BertConfig& c) {
  auto& g = e.g();
  // create_position_ids_from_input_ids: cumsum(ids != pad) · (ids != pad) + pad.
  const std::string pad = g.int64s({c.pad_token_id}, true);
  const std::string real =
      e.cast(g.add("Not", {g.add("Equal", {"input_ids", pad})}), ElemType::kInt64);
  const std::string positions =
      g.add("Add", {g.add("Mul", {g.add("CumSum", {real, g.int64s({1}, true)}), real}), pad});
  // RobertaModel given no token types adds type 0 everywhere.
  const std::string types = g.add(
      "ConstantOfShape", {g.add("Shape", {"input_ids"})},
      {Attribute::of_tensor("value", onnx::tensor_proto("", torch::zeros({1}, torch::kInt64)))});
  const std::string x = bert_body(e, c, "roberta", types, positions);
  // RobertaClassificationHead: dense → tanh → out_proj on <s>.
  const std::string h = g.add("Tanh", {e.linear(e.first_row(x), "classifier.dense")});
  return e.linear(h, "classifier.out_proj");
}

// ---- DeBERTa-v2/v3 -------------------------------------------------------------------------

// The c2p and p2c row tables over distances −D..D, and D: DebertaV2EncoderImpl::relative_index
// for every distance (row = clamp(±bucket(δ) + span, 0, 2·span − 1)), with D the first power-of-
// two multiple of the span at which both tables reach their clamps, so that clipping δ to
// [−D, D] changes no row (the bucket grows monotonically with |δ|).
struct RelativeTables {
  torch::Tensor c2p, p2c;  // [2D + 1] int64, indexed by δ + D
  int64_t reach = 0;       // D
};

RelativeTables relative_tables(const DebertaV2Config& c) {
  const int64_t span = c.attention_span();
  const int64_t top = 2 * span - 1;
  for (int64_t reach = std::max<int64_t>(span, 1); reach <= (int64_t{1} << 22); reach *= 2) {
    const torch::Tensor delta = torch::arange(-reach, reach + 1, torch::kInt64);
    const torch::Tensor rel = c.position_buckets > 0
                                  ? make_log_bucket_position(delta, c.position_buckets,
                                                             c.resolved_max_relative_positions())
                                        .to(torch::kInt64)
                                  : delta;
    RelativeTables t{torch::clamp(rel + span, 0, top), torch::clamp(-rel + span, 0, top), reach};
    const int64_t last = 2 * reach;
    if (t.c2p[0].item<int64_t>() == 0 && t.c2p[last].item<int64_t>() == top &&
        t.p2c[0].item<int64_t>() == top && t.p2c[last].item<int64_t>() == 0) {
      return t;
    }
  }
  throw UserError(fmt::format(
      "ONNX export: the relative positions of position_buckets {} and max_relative_positions "
      "{} reach no clamp within 2^22 tokens",
      c.position_buckets, c.resolved_max_relative_positions()));
}

// What every DeBERTa layer reads: the mask, the relative-embedding table, the row indices.
struct DebertaShared {
  std::string masked;     // [batch, 1, seq, seq] bool: true where XSoftmax masks
  std::string rel;        // [rows, hidden] (LayerNorm'ed when norm_rel_ebd)
  std::string c2p_index;  // [seq, seq] int64: row for query i, key j
  std::string p2c_index;  // [seq, seq] int64: row for key i, query j
};

// The c2p or p2c scores of one layer: content [batch, heads, len, d] against the projected
// relative table, gathered at `index` [len, other] → [batch, heads, len, other].
std::string relative_term(Exporter& e,
                          const DebertaV2Config& c,
                          const std::string& content,
                          const std::string& rel,
                          const std::string& proj,
                          const std::string& index) {
  auto& g = e.g();
  // [rows, heads·d] → [heads, d, rows]
  const std::string table =
      g.add("Transpose",
            {g.add("Reshape",
                   {e.linear(rel, proj), g.int64s({0, c.num_attention_heads, c.head_size()})})},
            {Attribute::of_ints("perm", {1, 2, 0})});
  const std::string att = g.add("MatMul", {content, table});  // [batch, heads, len, rows]
  // Expanded to [batch, heads, len, other], as GatherElements needs.
  const std::string shape =
      g.add("Concat", {e.slice(g.add("Shape", {content}), 0, 0, 2), g.add("Shape", {index})},
            {Attribute::of_int("axis", 0)});
  return g.add("GatherElements", {att, g.add("Expand", {index, shape})},
               {Attribute::of_int("axis", -1)});
}

// DisentangledSelfAttention + DebertaV2SelfOutput + intermediate + output of layer `p`.
std::string deberta_layer(Exporter& e,
                          const DebertaV2Config& c,
                          const std::string& p,
                          const std::string& x,
                          const DebertaShared& s,
                          bool first_query_only) {
  auto& g = e.g();
  const std::string a = p + "attention.self.";
  const int64_t heads = c.num_attention_heads, d = c.head_size();
  const std::string queries = first_query_only ? e.slice(x, 1, 0, 1) : x;
  const std::string q = e.split_heads(e.linear(queries, a + "query_proj"), heads, d);
  const std::string k = e.split_heads(e.linear(x, a + "key_proj"), heads, d);
  const std::string v = e.split_heads(e.linear(x, a + "value_proj"), heads, d);
  std::string scores = g.add("MatMul", {q, e.transpose_last(k)});
  if (c.relative_attention && c.c2p) {
    const std::string index = first_query_only ? e.slice(s.c2p_index, 0, 0, 1) : s.c2p_index;
    const std::string proj = a + (c.share_att_key ? "key_proj" : "pos_key_proj");
    scores = g.add("Add", {scores, relative_term(e, c, q, s.rel, proj, index)});
  }
  if (c.relative_attention && c.p2c) {
    const std::string index = first_query_only ? e.slice(s.p2c_index, 1, 0, 1) : s.p2c_index;
    const std::string proj = a + (c.share_att_key ? "query_proj" : "pos_query_proj");
    scores = g.add("Add", {scores, e.transpose_last(relative_term(e, c, k, s.rel, proj, index))});
  }
  // sqrt(head_size × scale_factor) in float32, as the reference computes it.
  scores = g.add("Div", {scores, g.float_scalar(std::sqrt(static_cast<float>(d) *
                                                          static_cast<float>(c.scale_factor())))});
  // XSoftmax: masked scores get finfo.min, masked probabilities exactly 0.
  const std::string masked = first_query_only ? e.slice(s.masked, 2, 0, 1) : s.masked;
  const std::string probs =
      g.add("Where", {masked, g.float_scalar(0.0f),
                      g.add("Softmax", {g.add("Where", {masked, g.float_scalar(kLowest), scores})},
                            {Attribute::of_int("axis", -1)})});
  return layer_tail(e, p, e.merge_heads(g.add("MatMul", {probs, v})), queries, c.hidden_act,
                    c.layer_norm_eps);
}

// DebertaV2Embeddings: word (+ position) (+ type) → embed_proj → LayerNorm → × mask.
std::string deberta_embeddings(Exporter& e, const DebertaV2Config& c, const std::string& maskf) {
  auto& g = e.g();
  const std::string emb = "deberta.embeddings.";
  std::string x = g.add("Gather", {e.weight(emb + "word_embeddings.weight"), "input_ids"});
  if (c.position_biased_input) {
    x = g.add("Add", {x, g.add("Gather", {e.weight(emb + "position_embeddings.weight"),
                                          e.unsqueeze(e.positions("input_ids"), {0})})});
  }
  if (c.type_vocab_size > 0) {
    x = g.add(
        "Add",
        {x, g.add("Gather", {e.weight(emb + "token_type_embeddings.weight"), "token_type_ids"})});
  }
  if (c.embedding_size != c.hidden_size) x = e.linear(x, emb + "embed_proj");
  return g.add("Mul", {e.layer_norm(x, emb + "LayerNorm", c.layer_norm_eps), maskf});
}

// ConvLayer (encoder.conv): Conv1d over the encoder input, masked, activation, LayerNorm with
// the first layer's output as residual, × mask.
std::string deberta_conv(Exporter& e,
                         const DebertaV2Config& c,
                         const std::string& input,
                         const std::string& residual,
                         const std::string& maskf) {
  auto& g = e.g();
  const std::string p = "deberta.encoder.conv.";
  const int64_t pad = (c.conv_kernel_size - 1) / 2;
  std::string out =
      g.add("Conv",
            {g.add("Transpose", {input}, {Attribute::of_ints("perm", {0, 2, 1})}),
             e.weight(p + "conv.weight"), e.weight(p + "conv.bias")},
            {Attribute::of_ints("kernel_shape", {c.conv_kernel_size}),
             Attribute::of_ints("pads", {pad, pad}), Attribute::of_int("group", c.conv_groups)});
  out = g.add("Transpose", {out}, {Attribute::of_ints("perm", {0, 2, 1})});
  const std::string padding = g.add("Equal", {maskf, g.float_scalar(0.0f)});
  out = e.activation(g.add("Where", {padding, g.float_scalar(0.0f), out}), c.conv_act);
  return g.add(
      "Mul",
      {e.layer_norm(g.add("Add", {residual, out}), p + "LayerNorm", c.layer_norm_eps), maskf});
}

// The mask and relative-position inputs of every layer, built once from attention_mask and the
// sequence length.
DebertaShared deberta_shared(Exporter& e, const DebertaV2Config& c) {
  auto& g = e.g();
  DebertaShared s;
  const std::string keep = g.add("Not", {g.add("Equal", {"attention_mask", g.int64s({0}, true)})});
  s.masked = g.add("Not", {g.add("And", {e.unsqueeze(keep, {1, 2}), e.unsqueeze(keep, {1, 3})})});
  if (!c.relative_attention) return s;
  s.rel = e.weight("deberta.encoder.rel_embeddings.weight");
  if (c.norm_rel_ebd_layer_norm)
    s.rel = e.layer_norm(s.rel, "deberta.encoder.LayerNorm", c.layer_norm_eps);
  const RelativeTables t = relative_tables(c);
  const std::string pos = e.positions("input_ids");
  // δ = row − column, clipped to ±D, as an index into the tables.
  const std::string delta =
      g.add("Add", {g.add("Clip", {g.add("Sub", {e.unsqueeze(pos, {1}), e.unsqueeze(pos, {0})}),
                                   g.int64s({-t.reach}, true), g.int64s({t.reach}, true)}),
                    g.int64s({t.reach}, true)});
  s.c2p_index = g.add("Gather", {g.initializer("deberta.relative_c2p_rows", t.c2p), delta});
  s.p2c_index = g.add("Gather", {g.initializer("deberta.relative_p2c_rows", t.p2c), delta});
  return s;
}

std::string deberta_logits(Exporter& e, const DebertaV2Config& c) {
  const std::string maskf = e.unsqueeze(e.cast("attention_mask", ElemType::kFloat), {2});
  const std::string embeddings = deberta_embeddings(e, c, maskf);
  const DebertaShared shared = deberta_shared(e, c);
  const bool conv = c.conv_kernel_size > 0;
  std::string x = embeddings;
  for (int64_t i = 0; i < c.num_hidden_layers; ++i) {
    // As DebertaV2EncoderImpl::forward: the last layer computes the first token only, unless
    // it is layer 0 and the ConvLayer after it needs every row.
    const bool first_only = i + 1 == c.num_hidden_layers && !(i == 0 && conv);
    x = deberta_layer(e, c, fmt::format("deberta.encoder.layer.{}.", i), x, shared, first_only);
    if (i == 0 && conv) x = deberta_conv(e, c, embeddings, x, maskf);
  }
  // ContextPooler (dense → pooler_hidden_act on the first token), then the classifier.
  const std::string pooled =
      e.activation(e.linear(e.first_row(x), "pooler.dense"), c.pooler_hidden_act);
  return e.linear(pooled, "classifier");
}

}  // namespace

OnnxFiles onnx_model_files(const SequenceClassifierImpl& model,
                           const OnnxExportOptions& options,
                           const std::string& data_location) {
  Exporter e(model, options.fp16_weights);
  auto& g = e.g();
  if (options.external_data) g.store_externally(data_location);
  const std::string& type = model.config().model_type;
  g.input("input_ids", ElemType::kInt64, kTokenDims);
  g.input("attention_mask", ElemType::kInt64, kTokenDims);
  if (model.uses_token_type_ids()) g.input("token_type_ids", ElemType::kInt64, kTokenDims);
  std::string logits;
  if (const auto* d = dynamic_cast<const DebertaV2ClassifierImpl*>(&model)) {
    logits = deberta_logits(e, d->deberta_config());
  } else if (dynamic_cast<const RobertaForSequenceClassificationImpl*>(&model)) {
    logits = roberta_logits(e, parse_bert_config(model.config().raw, "config.json", true));
  } else if (dynamic_cast<const BertForSequenceClassificationImpl*>(&model)) {
    logits = bert_logits(e, parse_bert_config(model.config().raw, "config.json", false));
  } else {
    throw std::invalid_argument("ONNX export: no graph for model_type " + type);
  }
  g.add_named("logits", "Identity", {logits});
  if (!options.external_data && g.initializer_bytes() > kMaxProtoBytes) {
    throw UserError(fmt::format(
        "ONNX export: the weights take {:.2f} GB, above the 2 GB one ONNX file holds inline; "
        "store them as external data",
        static_cast<double>(g.initializer_bytes()) / 1e9));
  }
  const int64_t labels = static_cast<int64_t>(model.config().id2label.size());
  g.output("logits", ElemType::kFloat, {{-1, "batch"}, {labels, ""}});
  OnnxFiles files;
  files.model = g.model_proto(type, kOnnxOpset, version(), {{"model_type", type}});
  if (options.external_data) {
    files.data_location = data_location;
    files.data = g.external_bytes();
  }
  return files;
}

std::string onnx_model_bytes(const SequenceClassifierImpl& model,
                             const OnnxExportOptions& options) {
  if (options.external_data) {
    throw std::invalid_argument("onnx_model_bytes: external data asked for; use onnx_model_files");
  }
  return onnx_model_files(model, options).model;
}

std::vector<std::filesystem::path> write_onnx(const SequenceClassifierImpl& model,
                                              const std::filesystem::path& path,
                                              const OnnxExportOptions& options) {
  OnnxExportOptions o = options;
  // The weights' size as the graph stores them (floating-point ones halved with fp16).
  uint64_t weights = 0;
  for (const auto& p : model.parameters()) {
    const bool halved = o.fp16_weights && p.is_floating_point();
    weights += static_cast<uint64_t>(p.numel()) * (halved ? 2 : p.element_size());
  }
  if (weights > kMaxProtoBytes) o.external_data = true;
  const OnnxFiles files = onnx_model_files(model, o, path.filename().string() + "_data");
  std::vector<std::filesystem::path> written;
  if (!files.data_location.empty()) {
    written.push_back(path.parent_path() / files.data_location);
    write_file_atomic(written.back(), files.data);
  }
  write_file_atomic(path, files.model);
  written.push_back(path);
  return written;
}

}  // namespace cohex::model
