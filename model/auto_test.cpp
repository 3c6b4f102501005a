// Dispatch, save/load round trips, label mapping, Hugging Face initialisation, RoBERTa's
// position ids and predict()'s batching, on the tiny fixtures and small random models.

#include "model/auto.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/progress.h"
#include "model/batching.h"
#include "model/bert.h"
#include "model/predict.h"
#include "model/roberta.h"
#include "tests/testing.h"

namespace cohex::model {
namespace {

namespace fs = std::filesystem;

Json small_config(const std::string& type) {
  return Json{{"model_type", type},
              {"vocab_size", 50},
              {"hidden_size", 48},
              {"num_hidden_layers", 2},
              {"num_attention_heads", 3},
              {"intermediate_size", 20},
              {"max_position_embeddings", 40},
              {"hidden_act", "gelu_new"},
              {"id2label", {{"1", "neutral"}, {"0", "Entailment"}}},
              {"initializer_range", 0.05}};
}

TEST(CreateClassifier, DispatchesOnModelType) {
  auto bert = create_classifier(small_config("bert"), "c.json");
  EXPECT_NE(dynamic_cast<BertForSequenceClassificationImpl*>(bert.get()), nullptr);
  EXPECT_TRUE(bert->uses_token_type_ids());
  auto roberta = create_classifier(small_config("roberta"), "c.json");
  EXPECT_NE(dynamic_cast<RobertaForSequenceClassificationImpl*>(roberta.get()), nullptr);
  EXPECT_FALSE(roberta->uses_token_type_ids());
  // id2label keys are read as integers, whatever their order in the file.
  EXPECT_EQ(bert->config().id2label, (std::vector<std::string>{"Entailment", "neutral"}));
  EXPECT_THROW(create_classifier(Json{{"model_type", "gpt2"}}, "c.json"), UserError);
  EXPECT_THROW(create_classifier(Json{{"hidden_size", 8}}, "c.json"), UserError);
}

TEST(CreateClassifier, RefusesUnsupportedFieldsByName) {
  auto expect_refused = [](Json config, const std::string& field) {
    try {
      create_classifier(config, "cfg.json");
      ADD_FAILURE() << field << " accepted";
    } catch (const UserError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cfg.json"), std::string::npos) << e.what();
    }
  };
  Json c = small_config("bert");
  c["position_embedding_type"] = "relative_key_query";
  expect_refused(c, "position_embedding_type");
  c = small_config("roberta");
  c["is_decoder"] = true;
  expect_refused(c, "is_decoder");
  c = small_config("bert");
  c["hidden_act"] = "swiglu";
  expect_refused(c, "hidden_act");
  c = small_config("bert");
  c["num_attention_heads"] = 5;
  expect_refused(c, "num_attention_heads");
  c = small_config("bert");
  c["id2label"] = {{"0", "a"}, {"2", "b"}};
  expect_refused(c, "id2label");
  c = small_config("bert");
  c["hidden_size"] = "big";
  expect_refused(c, "hidden_size");
}

TEST(ClassifierConfig, LabelsAndCoherence) {
  Json c{{"model_type", "bert"}, {"num_labels", 4}};
  auto cfg = parse_classifier_config(c, "c.json");
  EXPECT_EQ(cfg.id2label, (std::vector<std::string>{"LABEL_0", "LABEL_1", "LABEL_2", "LABEL_3"}));
  EXPECT_EQ(parse_classifier_config(Json{{"model_type", "bert"}}, "c.json").id2label.size(), 2u);
  try {
    coherence_labels(cfg);
    ADD_FAILURE() << "LABEL_0 mapped";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("LABEL_0"), std::string::npos);
  }
  ClassifierConfig nli;
  nli.id2label = {"CONTRADICTION", "neutral", "Entailment", "e"};
  EXPECT_EQ(coherence_labels(nli),
            (std::vector<Coherence>{Coherence::kC, Coherence::kN, Coherence::kE, Coherence::kE}));
}

TEST(CreateClassifier, HuggingFaceInitialisation) {
  Json c = small_config("roberta");
  c["vocab_size"] = 400;
  c["hidden_size"] = 96;
  auto model = create_classifier(c, "c.json");
  auto params = model->named_parameters();
  auto word = params["roberta.embeddings.word_embeddings.weight"];
  EXPECT_NEAR(word.std().item<double>(), 0.05, 0.005);
  EXPECT_EQ(word[1].abs().sum().item<double>(), 0.0);  // padding_idx row (pad_token_id 1)
  EXPECT_EQ(params["roberta.embeddings.position_embeddings.weight"][1].abs().sum().item<double>(),
            0.0);
  EXPECT_EQ(params["classifier.dense.bias"].abs().sum().item<double>(), 0.0);
  EXPECT_TRUE(
      torch::equal(params["roberta.encoder.layer.1.output.LayerNorm.weight"], torch::ones({96})));
  EXPECT_NEAR(params["classifier.out_proj.weight"].std().item<double>(), 0.05, 0.01);
  // The parameter names are the Hugging Face keys.
  for (const char* key : {"roberta.encoder.layer.0.attention.self.query.weight",
                          "roberta.encoder.layer.0.attention.output.dense.bias",
                          "roberta.encoder.layer.1.intermediate.dense.weight",
                          "roberta.embeddings.token_type_embeddings.weight"}) {
    EXPECT_TRUE(params.contains(key)) << key;
  }
  EXPECT_FALSE(params.contains("roberta.pooler.dense.weight"));
}

TEST(Roberta, PositionIdsCountRealTokensFromPaddingIdxPlusOne) {
  auto ids = torch::tensor({0, 5, 6, 2, 1, 1, 1, 1, 0, 5, 2, 7}, torch::kInt64).view({2, 6});
  auto want = torch::tensor({2, 3, 4, 5, 1, 1, 1, 1, 2, 3, 4, 5}, torch::kInt64).view({2, 6});
  EXPECT_TRUE(torch::equal(roberta_position_ids(ids, 1), want));
}

TEST(Roberta, LeftPaddingGivesTheSameLogits) {
  torch::NoGradGuard no_grad;
  auto model = create_classifier(small_config("roberta"), "c.json");
  model->eval();
  Batch plain, padded;
  plain.input_ids = torch::tensor({0, 7, 8, 9, 2}, torch::kInt64).view({1, 5});
  plain.attention_mask = torch::ones({1, 5}, torch::kInt64);
  padded.input_ids = torch::tensor({1, 1, 0, 7, 8, 9, 2}, torch::kInt64).view({1, 7});
  padded.attention_mask = torch::tensor({0, 0, 1, 1, 1, 1, 1}, torch::kInt64).view({1, 7});
  // The head reads the first position, so compare the hidden state of <s> instead.
  auto a = model->encode(plain).select(1, 0), b = model->encode(padded).select(1, 2);
  EXPECT_LT((a - b).abs().max().item<double>(), 1e-5);
}

TEST(Bert, InputLongerThanThePositionsIsAUserError) {
  auto model = create_classifier(small_config("bert"), "c.json");
  Batch b;
  b.input_ids = torch::zeros({1, 41}, torch::kInt64);
  b.attention_mask = torch::ones({1, 41}, torch::kInt64);
  EXPECT_THROW(model->forward(b), UserError);
}

TEST(SavePretrained, RoundTripsModelConfigAndTokenizer) {
  torch::NoGradGuard no_grad;
  for (const char* name : {"bert-tiny", "roberta-tiny"}) {
    SCOPED_TRACE(name);
    LoadOptions quiet;
    quiet.quiet = true;
    auto loaded = load_pretrained(testing::fixtures_dir() / name, quiet);
    fs::path out = testing::make_temp_dir("saved") / "model";
    save_pretrained(*loaded.model, *loaded.tokenizer, out);
    Json config = read_json_file((out / "config.json").string());
    EXPECT_EQ(config.at("model_type"), loaded.model->config().model_type);
    ASSERT_TRUE(config.at("architectures").is_array());
    EXPECT_EQ(config.at("id2label").size(), loaded.model->config().id2label.size());
    EXPECT_EQ(config.at("label2id").at(loaded.model->config().id2label[1]), 1);
    EXPECT_TRUE(fs::exists(out / "model.safetensors"));
    EXPECT_TRUE(fs::exists(out / "tokenizer_config.json"));
    EXPECT_TRUE(fs::exists(out / "special_tokens_map.json"));
    auto again = load_pretrained(out, quiet);
    EXPECT_TRUE(again.report.missing.empty());
    EXPECT_TRUE(again.report.unexpected.empty());
    Encoding e = loaded.tokenizer->encode_pair("Robot sees a mug.", "mug dropped", 0);
    EXPECT_EQ(again.tokenizer->encode_pair("Robot sees a mug.", "mug dropped", 0).input_ids,
              e.input_ids);
    Batch b = collate({&e}, loaded.tokenizer->pad_id(), loaded.model->uses_token_type_ids());
    EXPECT_TRUE(torch::equal(loaded.model->forward(b), again.model->forward(b)));
  }
}

TEST(Predict, BatchedResultsInInputOrder) {
  Progress::set_quiet(true);
  LoadOptions quiet;
  quiet.quiet = true;
  auto loaded = load_pretrained(testing::fixtures_dir() / "deberta-v3-tiny", quiet);
  std::vector<std::pair<std::string, std::string>> pairs = {
      {"Robot attempts to move to sink.", "dropped mug"},
      {"To boil water, robot has this plan - move to pot, pick up pot, move to sink.", ""},
      {"a", "b"},
      {"Robot sees pot is inside robot gripper.", "Robot failed to keep pot in the gripper"},
      {"x y z", "The robot plan failed because there was no step to fill the pot"}};
  PredictOptions three;
  three.batch_size = 3;
  auto batched = predict(*loaded.model, *loaded.tokenizer, pairs, three);
  ASSERT_EQ(batched.size(), pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    PredictOptions one;
    one.batch_size = 1;
    auto single = predict(*loaded.model, *loaded.tokenizer, {pairs[i]}, one);
    ASSERT_EQ(single.size(), 1u);
    ASSERT_EQ(batched[i].logits.size(), 3u);
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(batched[i].logits[k], single[0].logits[k], 1e-5) << i;
    }
    float sum = 0;
    for (float p : batched[i].probs) sum += p;
    EXPECT_NEAR(sum, 1.0f, 1e-5);
    EXPECT_EQ(batched[i].label, loaded.model->config().id2label[batched[i].label_index]);
    ASSERT_TRUE(batched[i].coherence.has_value());
    EXPECT_EQ(*batched[i].coherence,
              coherence_labels(loaded.model->config())[batched[i].label_index]);
  }
  PredictOptions bad;
  bad.batch_size = 0;
  EXPECT_THROW(predict(*loaded.model, *loaded.tokenizer, pairs, bad), UserError);
  EXPECT_TRUE(predict(*loaded.model, *loaded.tokenizer, {}, three).empty());
}

TEST(Collate, PadsOnTheRight) {
  Encoding a, b;
  a.input_ids = {5, 6, 7};
  a.token_type_ids = {0, 0, 1};
  b.input_ids = {8};
  b.token_type_ids = {0};
  Batch batch = collate({&a, &b}, /*pad_id=*/9, /*with_token_types=*/true);
  EXPECT_TRUE(
      torch::equal(batch.input_ids, torch::tensor({5, 6, 7, 8, 9, 9}, torch::kInt64).view({2, 3})));
  EXPECT_TRUE(torch::equal(batch.attention_mask,
                           torch::tensor({1, 1, 1, 1, 0, 0}, torch::kInt64).view({2, 3})));
  EXPECT_TRUE(torch::equal(batch.token_type_ids,
                           torch::tensor({0, 0, 1, 0, 0, 0}, torch::kInt64).view({2, 3})));
  EXPECT_FALSE(collate({&a}, 0, false).token_type_ids.defined());
}

}  // namespace
}  // namespace cohex::model
