// DeBERTa-v3's replaced token detection: the RTD labels, the generator's config,
// and gradient-disentangled embedding sharing — the RTD loss moves E_Δ and never E_G, the MLM
// loss moves E_G and never E_Δ, and the saved discriminator holds E_G + E_Δ.

#include "train/rtd.h"

#include <gtest/gtest.h>

#include "core/file_util.h"
#include "model/tokenizer_deberta_v2.h"
#include "model/weights.h"
#include "tests/testing.h"

namespace cohex::train {
namespace {
namespace fs = std::filesystem;

Json tiny_architecture() {
  return Json::parse(R"({"model_type": "deberta-v2", "vocab_size": 50, "hidden_size": 16,
    "num_hidden_layers": 2, "num_attention_heads": 2, "intermediate_size": 32,
    "max_position_embeddings": 64, "relative_attention": true, "position_buckets": 8,
    "pos_att_type": ["p2c", "c2p"], "share_att_key": true, "norm_rel_ebd": "layer_norm",
    "position_biased_input": false, "type_vocab_size": 0, "hidden_dropout_prob": 0.0,
    "attention_probs_dropout_prob": 0.0, "pad_token_id": 0})");
}

model::Batch tiny_batch() {
  model::Batch b;
  b.input_ids = torch::tensor({{1, 7, 8, 9, 2}, {1, 10, 11, 2, 0}}, torch::kInt64);
  b.attention_mask = torch::tensor({{1, 1, 1, 1, 1}, {1, 1, 1, 1, 0}}, torch::kInt64);
  return b;
}

TEST(Rtd, ReplacedTokenLabelsIgnoreSamplesEqualToTheOriginal) {
  const torch::Tensor original = torch::tensor({{1, 5, 6, 2}}, torch::kInt64);
  const torch::Tensor replaced = torch::tensor({{1, 5, 9, 2}}, torch::kInt64);  // 5 resampled
  EXPECT_TRUE(
      replaced_token_labels(original, replaced).equal(torch::tensor({{0.f, 0.f, 1.f, 0.f}})));
}

TEST(Rtd, GeneratorHasHalfTheLayersAndMustShareTheEmbeddingShape) {
  const Json d = tiny_architecture();
  Json g = rtd_generator_config(d, Json::object(), "a.json");
  EXPECT_EQ(g["num_hidden_layers"], 1);
  EXPECT_EQ(g["hidden_size"], 16);
  g = rtd_generator_config(d, {{"num_hidden_layers", 2}, {"intermediate_size", 16}}, "a.json");
  EXPECT_EQ(g["num_hidden_layers"], 2);
  EXPECT_EQ(g["intermediate_size"], 16);
  const std::string e = testing::user_error_of([&] {
    rtd_generator_config(d, {{"hidden_size", 8}, {"num_attention_heads", 2}}, "a.json");
  });
  EXPECT_NE(e.find("must have the discriminator's shape"), std::string::npos) << e;
}

TEST(Rtd, GradientDisentangledEmbeddingSharing) {
  torch::manual_seed(0);
  const Json d = tiny_architecture();
  RtdModel m(rtd_generator_config(d, Json::object(), "a.json"), d, "a.json");
  // E_Δ starts at zero: the discriminator first sees the generator's embeddings.
  EXPECT_EQ(m->delta().abs().sum().item<double>(), 0.0);
  torch::Tensor e_g = m->generator().word_embeddings();

  // The RTD loss reaches E_Δ but not E_G.
  m->zero_grad();
  m->discriminate(tiny_batch()).pow(2).sum().backward();
  EXPECT_FALSE(e_g.grad().defined() && e_g.grad().abs().sum().item<double>() > 0.0);
  ASSERT_TRUE(m->delta().grad().defined());
  EXPECT_GT(m->delta().grad().abs().sum().item<double>(), 0.0);

  // The MLM loss reaches E_G but not E_Δ.
  m->zero_grad();
  m->generator().forward(tiny_batch()).pow(2).sum().backward();
  ASSERT_TRUE(e_g.grad().defined());
  EXPECT_GT(e_g.grad().abs().sum().item<double>(), 0.0);
  EXPECT_FALSE(m->delta().grad().defined() && m->delta().grad().abs().sum().item<double>() > 0.0);

  // The saved discriminator's word embeddings are E_G + E_Δ.
  {
    torch::NoGradGuard no_grad;
    m->delta().normal_(0.0, 0.1);
  }
  model::TensorMap w = m->discriminator_weights();
  EXPECT_TRUE(
      w.at("deberta.embeddings.word_embeddings.weight").equal(e_g.detach() + m->delta().detach()));
  EXPECT_TRUE(w.count("mask_predictions.classifier.weight"));
  EXPECT_FALSE(w.count("generator.deberta.embeddings.word_embeddings.weight"));
}

TEST(Rtd, SavedFolderLoadsBackBitForBit) {
  torch::manual_seed(1);
  const Json d = tiny_architecture();
  const Json g = rtd_generator_config(d, Json::object(), "a.json");
  RtdModel a(g, d, "a.json");
  {
    torch::NoGradGuard no_grad;
    a->delta().normal_(0.0, 0.1);
  }
  const fs::path dir = testing::make_temp_dir("rtd");
  model::DebertaV2Tokenizer tokenizer(testing::fixtures_dir() / "deberta-v3-tiny");
  a->save(tokenizer, dir / "folder");
  EXPECT_EQ(read_json_file((dir / "folder/config.json").string())["architectures"],
            Json::array({"DebertaV2Model"}));
  torch::manual_seed(2);
  RtdModel b(g, d, "a.json");
  b->load(dir / "folder");
  EXPECT_TRUE(b->delta().equal(a->delta()));
  a->eval();
  b->eval();
  EXPECT_TRUE(b->discriminate(tiny_batch()).equal(a->discriminate(tiny_batch())));
  EXPECT_TRUE(b->generator().forward(tiny_batch()).equal(a->generator().forward(tiny_batch())));
  const std::string e = testing::user_error_of([&] { b->load(dir); });
  EXPECT_NE(e.find("not an RTD folder"), std::string::npos) << e;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cohex::train
