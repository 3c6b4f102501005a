// Heads by name (paper's transfer from NLI): an NLI head's rows are reused by label name
// whatever their order; a base encoder or another task's head gets a fresh 3-way head.

#include "train/model_init.h"

#include <gtest/gtest.h>

#include "model/batching.h"
#include "train/test_fixtures.h"

namespace cohex::train {
namespace {
namespace fs = std::filesystem;

class ModelInitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    src_ = testing::fixtures_dir() / "deberta-v3-tiny";
    dir_ = testing::make_temp_dir("model-init");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A copy of the fixture with `config` edited and weights `weights`.
  fs::path variant(const std::string& name, const Json& config, const model::TensorMap& weights) {
    fs::path d = dir_ / name;
    fs::create_directories(d);
    for (const char* f : {"spm.model", "tokenizer_config.json", "special_tokens_map.json"}) {
      if (fs::exists(src_ / f)) fs::copy_file(src_ / f, d / f);
    }
    write_file_atomic(d / "config.json", config.dump(2));
    model::write_safetensors(d / "model.safetensors", weights);
    return d;
  }

  torch::Tensor logits_of(const InitializedModel& m) {
    torch::NoGradGuard no_grad;
    m.model->eval();
    model::Encoding a =
        m.tokenizer->encode_pair("Robot attempts to pick up pot.", "The pot was dropped.", 64);
    model::Encoding b = m.tokenizer->encode_pair(
        "To boil water, robot has this plan - move to "
        "pot.",
        "Wrong plan", 64);
    return m.model->forward(
        model::collate({&a, &b}, m.tokenizer->pad_id(), m.model->uses_token_type_ids()));
  }

  Json config() { return read_json_file((src_ / "config.json").string()); }
  model::TensorMap weights() { return model::read_model_weights(src_); }

  fs::path src_;
  fs::path dir_;
};

TEST_F(ModelInitTest, NliHeadInOrderIsReusedAsIs) {
  ModelOptions o;
  o.init = src_.string();
  InitializedModel m = initialize_model(o);
  EXPECT_EQ(m.model->config().id2label,
            (std::vector<std::string>{"entailment", "neutral", "contradiction"}));
  EXPECT_NE(m.note.find("reusing the NLI head"), std::string::npos) << m.note;
  auto w = weights();
  auto state = model::state_dict(*m.model);
  EXPECT_TRUE(torch::equal(state.at("classifier.weight"), w.at("classifier.weight")));
  EXPECT_EQ(m.model->config().raw.at("architectures")[0], "DebertaV2ForSequenceClassification");
}

TEST_F(ModelInitTest, NliHeadInAnotherOrderIsReorderedByName) {
  // The same model with its head rows stored as contradiction, neutral, entailment (as
  // roberta-large-mnli orders them), in upper case.
  Json c = config();
  c["id2label"] = {{"0", "CONTRADICTION"}, {"1", "NEUTRAL"}, {"2", "ENTAILMENT"}};
  c["label2id"] = {{"CONTRADICTION", 0}, {"NEUTRAL", 1}, {"ENTAILMENT", 2}};
  model::TensorMap w = weights();
  torch::Tensor reverse = torch::tensor({2, 1, 0}, torch::kInt64);
  w["classifier.weight"] = w["classifier.weight"].index_select(0, reverse);
  w["classifier.bias"] = w["classifier.bias"].index_select(0, reverse);
  ModelOptions o;
  o.init = variant("reordered", c, w).string();
  InitializedModel permuted = initialize_model(o);
  EXPECT_EQ(permuted.model->config().id2label,
            (std::vector<std::string>{"ENTAILMENT", "NEUTRAL", "CONTRADICTION"}));
  EXPECT_NE(permuted.note.find("reordered"), std::string::npos) << permuted.note;

  ModelOptions orig;
  orig.init = src_.string();
  InitializedModel original = initialize_model(orig);
  // Same function, outputs in the same (E, N, C) order.
  EXPECT_TRUE(torch::equal(logits_of(original), logits_of(permuted)));
  EXPECT_EQ(permuted.model->config().raw.at("label2id").at("ENTAILMENT").get<int>(), 0);
}

TEST_F(ModelInitTest, BaseEncoderGetsAFreshHead) {
  Json c = config();
  c["id2label"] = {{"0", "LABEL_0"}, {"1", "LABEL_1"}};
  c.erase("label2id");
  model::TensorMap w = weights();
  w.erase("classifier.weight");
  w.erase("classifier.bias");
  ModelOptions o;
  o.init = variant("base", c, w).string();
  torch::manual_seed(0);
  InitializedModel m = initialize_model(o);
  EXPECT_NE(m.note.find("fresh 3-way head"), std::string::npos) << m.note;
  EXPECT_EQ(m.model->config().id2label, kFreshHeadLabels);
  auto state = model::state_dict(*m.model);
  EXPECT_EQ(state.at("classifier.weight").size(0), 3);
  EXPECT_TRUE(torch::equal(state.at("deberta.embeddings.word_embeddings.weight"),
                           w.at("deberta.embeddings.word_embeddings.weight")));
  // The fresh head is Hugging Face's init (bias zero), drawn from the seeded generator.
  EXPECT_TRUE(torch::equal(state.at("classifier.bias"), torch::zeros({3})));
  torch::manual_seed(0);
  InitializedModel again = initialize_model(o);
  EXPECT_TRUE(torch::equal(state.at("classifier.weight"),
                           model::state_dict(*again.model).at("classifier.weight")));
}

TEST_F(ModelInitTest, AnotherTasksThreeLabelHeadIsReplaced) {
  Json c = config();
  c["id2label"] = {{"0", "positive"}, {"1", "negative"}, {"2", "mixed"}};
  ModelOptions o;
  o.init = variant("sentiment", c, weights()).string();
  InitializedModel m = initialize_model(o);
  EXPECT_NE(m.note.find("fresh 3-way head"), std::string::npos) << m.note;
  EXPECT_FALSE(torch::equal(model::state_dict(*m.model).at("classifier.weight"),
                            weights().at("classifier.weight")));
}

TEST_F(ModelInitTest, ArchitectureConfigIsRandomlyInitialised) {
  ModelOptions o;
  o.init = (src_ / "config.json").string();  // its folder holds the tokenizer files
  o.dropout = 0.2;
  torch::manual_seed(1);
  InitializedModel m = initialize_model(o);
  EXPECT_NE(m.note.find("randomly initialised"), std::string::npos) << m.note;
  EXPECT_EQ(m.model->config().id2label, kFreshHeadLabels);
  EXPECT_DOUBLE_EQ(m.model->config().raw.at("hidden_dropout_prob").get<double>(), 0.2);
  EXPECT_FALSE(
      torch::equal(model::state_dict(*m.model).at("deberta.embeddings.word_embeddings.weight"),
                   weights().at("deberta.embeddings.word_embeddings.weight")));
}

TEST_F(ModelInitTest, LoadModelFolderRequiresCompleteWeights) {
  model::TensorMap w = weights();
  w.erase("classifier.bias");
  fs::path d = variant("incomplete", config(), w);
  EXPECT_THROW(load_model_folder(d), UserError);
}

}  // namespace
}  // namespace cohex::train
