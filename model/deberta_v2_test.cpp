// DeBERTa-v2 beyond the golden checkpoint: config parsing and refusals, parameter names for
// other shapes, relative positions, padding invariance, training (dropout, gradients).

#include "model/deberta_v2.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"
#include "model/weights.h"

namespace cohex::model {
namespace {

// A shape unlike the fixture's: clamped relative positions (no buckets), separate position
// projections, token types, absolute positions, an embedding projection, gelu_new.
Json other_shape_config() {
  return Json{{"model_type", "deberta-v2"},
              {"vocab_size", 50},
              {"hidden_size", 48},
              {"embedding_size", 40},
              {"num_hidden_layers", 3},
              {"num_attention_heads", 3},
              {"intermediate_size", 96},
              {"hidden_act", "gelu_new"},
              {"hidden_dropout_prob", 0.1},
              {"attention_probs_dropout_prob", 0.1},
              {"max_position_embeddings", 64},
              {"type_vocab_size", 2},
              {"relative_attention", true},
              {"position_buckets", 0},
              {"max_relative_positions", 8},
              {"share_att_key", false},
              {"pos_att_type", "c2p|p2c"},
              {"position_biased_input", true},
              {"norm_rel_ebd", "layer_norm"},
              {"pooler_dropout", 0.1},
              {"pooler_hidden_act", "tanh"},
              {"layer_norm_eps", 1e-7},
              {"pad_token_id", 0},
              {"id2label", {{"0", "yes"}, {"1", "no"}}}};
}

// DeBERTa-v3's layout (log buckets, shared keys, no token types) plus the v2 ConvLayer and an
// explicit attention_head_size.
Json v3_with_conv_config() {
  return Json{{"model_type", "deberta-v2"},
              {"vocab_size", 60},
              {"hidden_size", 32},
              {"num_hidden_layers", 2},
              {"num_attention_heads", 2},
              {"attention_head_size", 16},
              {"intermediate_size", 40},
              {"hidden_dropout_prob", 0.0},
              {"attention_probs_dropout_prob", 0.0},
              {"max_position_embeddings", 128},
              {"relative_attention", true},
              {"position_buckets", 8},
              {"max_relative_positions", -1},
              {"share_att_key", true},
              {"pos_att_type", {"p2c", "c2p"}},
              {"position_biased_input", false},
              {"norm_rel_ebd", "layer_norm"},
              {"conv_kernel_size", 3},
              {"conv_act", "gelu"},
              {"type_vocab_size", 0},
              {"id2label", {{"0", "entailment"}, {"1", "neutral"}, {"2", "contradiction"}}}};
}

std::shared_ptr<DebertaV2ClassifierImpl> build(const Json& config, DebertaV2Options options = {}) {
  return std::make_shared<DebertaV2ClassifierImpl>(parse_deberta_v2_config(config, "test.json"),
                                                   options);
}

// A right-padded batch of random token ids with the given lengths (pad id 0).
Batch random_batch(const std::vector<int64_t>& lengths, int64_t vocab, int64_t pad_to = 0) {
  int64_t seq = pad_to;
  for (int64_t n : lengths) seq = std::max(seq, n);
  const int64_t batch = static_cast<int64_t>(lengths.size());
  Batch b;
  b.input_ids = torch::zeros({batch, seq}, torch::kInt64);
  b.attention_mask = torch::zeros({batch, seq}, torch::kInt64);
  b.token_type_ids = torch::zeros({batch, seq}, torch::kInt64);
  for (int64_t i = 0; i < batch; ++i) {
    const int64_t n = lengths[i];
    b.input_ids[i].narrow(0, 0, n).copy_(torch::randint(1, vocab, {n}, torch::kInt64));
    b.attention_mask[i].narrow(0, 0, n).fill_(1);
    b.token_type_ids[i].narrow(0, n / 2, n - n / 2).fill_(1);
  }
  return b;
}

Batch row(const Batch& b, int64_t i, int64_t length) {
  Batch r;
  r.input_ids = b.input_ids.narrow(0, i, 1).narrow(1, 0, length);
  r.attention_mask = b.attention_mask.narrow(0, i, 1).narrow(1, 0, length);
  r.token_type_ids = b.token_type_ids.narrow(0, i, 1).narrow(1, 0, length);
  return r;
}

std::set<std::string> parameter_names(const torch::nn::Module& m) {
  std::set<std::string> names;
  for (const auto& p : m.named_parameters()) names.insert(p.key());
  return names;
}

void expect_user_error(Json config, const std::string& key) {
  SCOPED_TRACE(key);
  try {
    parse_deberta_v2_config(config, "bad/config.json");
    ADD_FAILURE() << "accepted " << config.dump();
  } catch (const UserError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad/config.json"), std::string::npos) << what;
    EXPECT_NE(what.find(key), std::string::npos) << what;
  }
}

TEST(DebertaV2Config, DefaultsAreHuggingFaces) {
  const DebertaV2Config c = parse_deberta_v2_config({{"model_type", "deberta-v2"}}, "c.json");
  EXPECT_EQ(c.vocab_size, 128100);
  EXPECT_EQ(c.hidden_size, 1536);
  EXPECT_EQ(c.num_hidden_layers, 24);
  EXPECT_EQ(c.intermediate_size, 6144);
  EXPECT_FALSE(c.relative_attention);
  EXPECT_TRUE(c.position_biased_input);
  EXPECT_EQ(c.type_vocab_size, 0);
  EXPECT_DOUBLE_EQ(c.layer_norm_eps, 1e-7);
  EXPECT_EQ(c.pooler_hidden_size, c.hidden_size);
  EXPECT_EQ(c.embedding_size, c.hidden_size);
  EXPECT_EQ(c.resolved_max_relative_positions(), 512);
  EXPECT_EQ(c.scale_factor(), 1);
  EXPECT_EQ(c.base.id2label, (std::vector<std::string>{"LABEL_0", "LABEL_1"}));
}

TEST(DebertaV2Config, PosAttTypeAsStringOrList) {
  Json j = {{"model_type", "deberta-v2"}, {"pos_att_type", " C2P | p2c"}};
  DebertaV2Config c = parse_deberta_v2_config(j, "c.json");
  EXPECT_TRUE(c.c2p && c.p2c);
  EXPECT_EQ(c.scale_factor(), 3);
  j["pos_att_type"] = {"p2c"};
  c = parse_deberta_v2_config(j, "c.json");
  EXPECT_TRUE(c.p2c);
  EXPECT_FALSE(c.c2p);
  EXPECT_EQ(c.scale_factor(), 2);
  j["position_buckets"] = 256;
  j["relative_attention"] = true;
  EXPECT_EQ(parse_deberta_v2_config(j, "c.json").attention_span(), 256);
}

TEST(DebertaV2Config, LabelsAndIgnoredKeys) {
  Json j = {{"model_type", "deberta-v2"},
            {"num_labels", 3},
            {"architectures", {"DebertaV2ForSequenceClassification"}},
            {"some_unknown_key", 1}};
  DebertaV2Config c = parse_deberta_v2_config(j, "c.json");
  EXPECT_EQ(c.num_labels(), 3);
  EXPECT_EQ(c.base.id2label[2], "LABEL_2");
  EXPECT_EQ(c.ignored_keys, std::vector<std::string>{"some_unknown_key"});
  j["id2label"] = {{"1", "b"}, {"0", "a"}};  // id2label wins over num_labels
  c = parse_deberta_v2_config(j, "c.json");
  EXPECT_EQ(c.base.id2label, (std::vector<std::string>{"a", "b"}));
}

TEST(DebertaV2Config, RefusesWhatItCannotReproduce) {
  const Json base = other_shape_config();
  auto with = [&](const std::string& key, const Json& value) {
    Json j = base;
    j[key] = value;
    return j;
  };
  expect_user_error(with("model_type", "bert"), "model_type");
  expect_user_error(with("conv_kernel_size", 2), "conv_kernel_size");
  expect_user_error(with("hidden_act", "gelu_foo"), "hidden_act");
  expect_user_error(with("pooler_hidden_act", "swishy"), "pooler_hidden_act");
  expect_user_error(with("pooler_hidden_size", 24), "pooler_hidden_size");
  expect_user_error(with("num_attention_heads", 5), "num_attention_heads");
  expect_user_error(with("attention_head_size", 20), "attention_head_size");
  expect_user_error(with("pos_att_type", "c2p|x2y"), "pos_att_type");
  expect_user_error(with("pos_att_type", 3), "pos_att_type");
  expect_user_error(with("norm_rel_ebd", "batch_norm"), "norm_rel_ebd");
  expect_user_error(with("hidden_dropout_prob", 1.0), "hidden_dropout_prob");
  expect_user_error(with("pad_token_id", 50), "pad_token_id");
  expect_user_error(with("hidden_size", "big"), "hidden_size");
  expect_user_error(with("id2label", Json{{"0", "a"}, {"2", "b"}}), "id2label");
  expect_user_error(with("position_buckets", 1), "position_buckets");
  expect_user_error(with("pruned_heads", Json{{"0", {1}}}), "pruned_heads");
}

TEST(DebertaV2, ParameterNamesAreHuggingFaceKeys) {
  auto model = build(other_shape_config());
  std::set<std::string> want = {
      "deberta.embeddings.word_embeddings.weight",
      "deberta.embeddings.position_embeddings.weight",
      "deberta.embeddings.token_type_embeddings.weight",
      "deberta.embeddings.embed_proj.weight",
      "deberta.embeddings.LayerNorm.weight",
      "deberta.embeddings.LayerNorm.bias",
      "deberta.encoder.rel_embeddings.weight",
      "deberta.encoder.LayerNorm.weight",
      "deberta.encoder.LayerNorm.bias",
      "pooler.dense.weight",
      "pooler.dense.bias",
      "classifier.weight",
      "classifier.bias",
  };
  for (int layer = 0; layer < 3; ++layer) {
    const std::string p = "deberta.encoder.layer." + std::to_string(layer) + ".";
    for (const char* linear :
         {"attention.self.query_proj", "attention.self.key_proj", "attention.self.value_proj",
          "attention.self.pos_key_proj", "attention.self.pos_query_proj", "attention.output.dense",
          "attention.output.LayerNorm", "intermediate.dense", "output.dense", "output.LayerNorm"}) {
      want.insert(p + linear + ".weight");
      want.insert(p + linear + ".bias");
    }
  }
  EXPECT_EQ(parameter_names(*model), want);

  // Shapes follow the config: 2 × max_relative_positions relative rows, 40-wide embeddings.
  auto params = model->named_parameters();
  EXPECT_EQ(params["deberta.encoder.rel_embeddings.weight"].sizes(), (at::IntArrayRef{16, 48}));
  EXPECT_EQ(params["deberta.embeddings.word_embeddings.weight"].sizes(), (at::IntArrayRef{50, 40}));
  EXPECT_EQ(params["classifier.weight"].sizes(), (at::IntArrayRef{2, 48}));

  auto conv = build(v3_with_conv_config());
  const std::set<std::string> names = parameter_names(*conv);
  EXPECT_TRUE(names.count("deberta.encoder.conv.conv.weight"));
  EXPECT_TRUE(names.count("deberta.encoder.conv.LayerNorm.weight"));
  EXPECT_FALSE(names.count("deberta.encoder.layer.0.attention.self.pos_key_proj.weight"));
  EXPECT_FALSE(names.count("deberta.embeddings.token_type_embeddings.weight"));
  EXPECT_FALSE(names.count("deberta.embeddings.position_embeddings.weight"));
  EXPECT_EQ(conv->named_parameters()["deberta.encoder.rel_embeddings.weight"].size(0), 16);
}

TEST(DebertaV2, InitialisationIsHuggingFaces) {
  torch::manual_seed(1);
  auto model = build(other_shape_config());
  auto params = model->named_parameters();
  const torch::Tensor w = params["deberta.encoder.layer.0.intermediate.dense.weight"];
  EXPECT_NEAR(w.std().item<double>(), 0.02, 0.002);
  EXPECT_NEAR(w.mean().item<double>(), 0.0, 0.002);
  EXPECT_NEAR(params["deberta.encoder.rel_embeddings.weight"].std().item<double>(), 0.02, 0.005);
  EXPECT_EQ(params["deberta.encoder.layer.0.intermediate.dense.bias"].abs().sum().item<double>(),
            0.0);
  EXPECT_TRUE(torch::equal(params["deberta.embeddings.LayerNorm.weight"], torch::ones({48})));
  EXPECT_TRUE(torch::equal(params["deberta.embeddings.LayerNorm.bias"], torch::zeros({48})));
  // The padding row (pad_token_id 0) of the word embeddings starts at zero.
  EXPECT_EQ(params["deberta.embeddings.word_embeddings.weight"][0].abs().sum().item<double>(), 0.0);
  EXPECT_GT(params["deberta.embeddings.word_embeddings.weight"][1].abs().sum().item<double>(), 0.0);
}

TEST(DebertaV2, LogBucketPositions) {
  const int64_t buckets = 16, max_position = 512, mid = buckets / 2;
  const torch::Tensor d = torch::arange(-600, 601, torch::kInt64);
  const torch::Tensor b = make_log_bucket_position(d, buckets, max_position).to(torch::kInt64);
  const auto* dv = d.data_ptr<int64_t>();
  const auto* bv = b.data_ptr<int64_t>();
  const int64_t n = d.numel();
  for (int64_t i = 0; i < n; ++i) {
    if (std::abs(dv[i]) <= mid) EXPECT_EQ(bv[i], dv[i]);           // identity near zero
    EXPECT_EQ(bv[n - 1 - i], -bv[i]);                              // odd symmetry
    if (i > 0) EXPECT_GE(bv[i], bv[i - 1]);                        // monotone
    if (dv[i] == max_position - 1) EXPECT_EQ(bv[i], 2 * mid - 1);  // log maps onto mid..2mid-1
  }
  EXPECT_GT(bv[n - 1], mid);  // distances beyond mid are compressed, not clamped to mid
  const torch::Tensor rel = build_relative_position(5, 7, /*bucket_size=*/-1, /*max_position=*/-1);
  ASSERT_EQ(rel.sizes(), (at::IntArrayRef{5, 7}));
  EXPECT_EQ(rel[4][1].item<int64_t>(), 3);
  EXPECT_EQ(rel[0][6].item<int64_t>(), -6);
}

// Each example's logits alone equal its logits in a padded batch.
void expect_padding_invariant(const Json& config) {
  torch::manual_seed(7);
  auto model = build(config);
  model->eval();
  torch::NoGradGuard no_grad;
  const std::vector<int64_t> lengths = {9, 21, 14};
  const Batch batch = random_batch(lengths, config["vocab_size"].get<int64_t>(), /*pad_to=*/26);
  const torch::Tensor batched = model->forward(batch);
  ASSERT_EQ(batched.sizes(), (at::IntArrayRef{3, model->deberta_config().num_labels()}));
  EXPECT_TRUE(torch::isfinite(batched).all().item<bool>());
  for (int64_t i = 0; i < 3; ++i) {
    const torch::Tensor alone = model->forward(row(batch, i, lengths[i]));
    EXPECT_LE((alone[0] - batched[i]).abs().max().item<double>(), 1e-5) << "example " << i;
  }
}

TEST(DebertaV2, PaddingDoesNotChangeLogits) {
  expect_padding_invariant(other_shape_config());
  expect_padding_invariant(v3_with_conv_config());
}

TEST(DebertaV2, TrimmedRelativeTableMatchesFullTableInValuesAndGradients) {
  for (const Json& base : {other_shape_config(), v3_with_conv_config()}) {
    Json config = base;
    config["hidden_dropout_prob"] = 0.0;
    config["attention_probs_dropout_prob"] = 0.0;
    config["pooler_dropout"] = 0.0;
    torch::manual_seed(3);
    auto trimmed = build(config);
    DebertaV2Options full;
    full.trim_relative_span = false;
    auto untrimmed = build(config, full);
    const LoadReport report = load_weights(*untrimmed, state_dict(*trimmed), "copy", 0.02);
    ASSERT_TRUE(report.missing.empty());
    // Short enough that the trimmed table is smaller for the bucketed config.
    const Batch batch = random_batch({3, 5}, config["vocab_size"].get<int64_t>());
    const torch::Tensor a = trimmed->forward(batch);
    const torch::Tensor b = untrimmed->forward(batch);
    EXPECT_LE((a - b).abs().max().item<double>(), 1e-6);
    (a.square().sum()).backward();
    (b.square().sum()).backward();
    auto pa = trimmed->named_parameters();
    auto pb = untrimmed->named_parameters();
    for (const auto& p : pa) {
      const torch::Tensor ga = p.value().grad(), gb = pb[p.key()].grad();
      ASSERT_TRUE(ga.defined() && gb.defined()) << p.key();
      EXPECT_LE((ga - gb).abs().max().item<double>(), 1e-6) << p.key();
    }
  }
}

TEST(DebertaV2, EvalLogitsSkipTheLastLayersOtherTokensAndMatchTheFullEncoder) {
  Json one_layer = v3_with_conv_config();
  one_layer["num_hidden_layers"] = 1;
  Json one_layer_no_conv = one_layer;
  one_layer_no_conv["conv_kernel_size"] = 0;
  const struct {
    Json config;
    int64_t rows;  // rows encode_for_head keeps in eval mode
  } cases[] = {{other_shape_config(), 1},
               {v3_with_conv_config(), 1},
               {one_layer, 7},  // the ConvLayer after layer 0 reads every row of it
               {one_layer_no_conv, 1}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.config.dump());
    torch::manual_seed(5);
    auto model = build(c.config);
    const Batch b = random_batch({7, 4, 1}, c.config["vocab_size"].get<int64_t>());
    model->eval();
    torch::NoGradGuard no_grad;
    const torch::Tensor head = model->encode_for_head(b);
    EXPECT_EQ(head.size(1), c.rows);
    const torch::Tensor full = model->classify(model->encode(b));  // [3, labels]
    const torch::Tensor fast = model->forward(b);
    EXPECT_EQ(fast.sizes(), full.sizes());
    EXPECT_LE((fast - full).abs().max().item<double>(), 1e-6);
    // The first token's last hidden state itself is the full encoder's row 0.
    EXPECT_LE((head.select(1, 0) - model->encode(b).select(1, 0)).abs().max().item<double>(), 1e-6);
    model->train();
    EXPECT_EQ(model->encode_for_head(b).size(1), 7);  // training: every row, as before
  }
}

TEST(DebertaV2, TrainingReachesEveryParameterAndDropoutFollowsMode) {
  for (const Json& config : {other_shape_config(), v3_with_conv_config()}) {
    torch::manual_seed(11);
    auto model = build(config);
    // Longer than max_relative_positions and than the buckets' linear range, padded.
    const Batch batch = random_batch({30, 12, 19}, config["vocab_size"].get<int64_t>());
    const torch::Tensor labels = torch::tensor({0, 1, 1}, torch::kInt64);
    model->train();
    const torch::Tensor logits = model->forward(batch);
    ASSERT_TRUE(torch::isfinite(logits).all().item<bool>());
    torch::nn::functional::cross_entropy(logits, labels).backward();
    for (const auto& p : model->named_parameters()) {
      const torch::Tensor g = p.value().grad();
      ASSERT_TRUE(g.defined()) << p.key() << " got no gradient";
      EXPECT_TRUE(torch::isfinite(g).all().item<bool>()) << p.key();
      EXPECT_GT(g.abs().sum().item<double>(), 0.0) << p.key() << " has an all-zero gradient";
    }
    // The padding row of the word embeddings gets no gradient (nn.Embedding padding_idx).
    EXPECT_EQ(model->named_parameters()["deberta.embeddings.word_embeddings.weight"]
                  .grad()[0]
                  .abs()
                  .sum()
                  .item<double>(),
              0.0);
    torch::NoGradGuard no_grad;
    const bool has_dropout = config["hidden_dropout_prob"].get<double>() > 0;
    EXPECT_EQ(!torch::equal(model->forward(batch), model->forward(batch)), has_dropout);
    model->eval();
    EXPECT_TRUE(torch::equal(model->forward(batch), model->forward(batch)));
  }
}

TEST(DebertaV2, AdamStepsReduceTheLoss) {
  Json config = other_shape_config();
  config["hidden_dropout_prob"] = 0.0;
  config["attention_probs_dropout_prob"] = 0.0;
  config["pooler_dropout"] = 0.0;
  torch::manual_seed(5);
  auto model = build(config);
  model->train();
  const Batch batch = random_batch({10, 7, 12, 9}, 50);
  const torch::Tensor labels = torch::tensor({0, 1, 1, 0}, torch::kInt64);
  torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(1e-3));
  double first = 0, last = 0;
  for (int step = 0; step < 15; ++step) {
    adam.zero_grad();
    const torch::Tensor loss = torch::nn::functional::cross_entropy(model->forward(batch), labels);
    loss.backward();
    adam.step();
    (step == 0 ? first : last) = loss.item<double>();
  }
  EXPECT_LT(last, first * 0.5);
}

TEST(DebertaV2, BadInputsAreUserErrors) {
  auto model = build(other_shape_config());
  model->eval();
  torch::NoGradGuard no_grad;
  Batch b = random_batch({5}, 50);
  b.input_ids[0][2] = 50;  // == vocab_size
  EXPECT_THROW(model->forward(b), UserError);
  b = random_batch({5}, 50);
  b.token_type_ids[0][1] = 2;  // == type_vocab_size
  EXPECT_THROW(model->forward(b), UserError);
  EXPECT_THROW(model->forward(random_batch({65}, 50)), UserError);  // > max_position_embeddings
  EXPECT_NO_THROW(model->forward(random_batch({64}, 50)));
}

TEST(DebertaV2, MakeDebertaV2BuildsTheInterface) {
  SequenceClassifier model = make_deberta_v2(other_shape_config(), "test.json");
  EXPECT_EQ(model->config().model_type, "deberta-v2");
  EXPECT_EQ(model->config().id2label, (std::vector<std::string>{"yes", "no"}));
  EXPECT_TRUE(model->uses_token_type_ids());
  model->eval();
  torch::NoGradGuard no_grad;
  const Batch b = random_batch({6, 4}, 50);
  const torch::Tensor hidden = model->encode(b);
  EXPECT_EQ(hidden.sizes(), (at::IntArrayRef{2, 6, 48}));
  EXPECT_EQ(model->classify(hidden).sizes(), (at::IntArrayRef{2, 2}));
  // Without token types the model is the same function of the ids (type row 0 added).
  EXPECT_FALSE(make_deberta_v2(v3_with_conv_config(), "v3.json")->uses_token_type_ids());
}

}  // namespace
}  // namespace cohex::model
