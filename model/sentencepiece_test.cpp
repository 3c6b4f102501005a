#include "model/sentencepiece.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "tests/testing.h"

namespace cohex::model {
namespace {

// The shim must work in a process that also runs LibTorch (the reason it exists).
TEST(SentencePiece, LoadsBesideLibTorch) {
  auto t = torch::ones({2, 2}).matmul(torch::ones({2, 2}));
  EXPECT_EQ(t.sum().item<float>(), 8.0f);
  SentencePiece sp(testing::fixtures_dir() / "deberta-v3-tiny" / "spm.model");
  EXPECT_EQ(sp.piece_size(), 400);
  std::vector<std::string> pieces;
  for (int id : sp.encode("Robot attempts")) pieces.push_back(sp.id_to_piece(id));
  // Hugging Face's DebertaV2Tokenizer gives these pieces (deberta-v3-tiny.golden.json case 0).
  EXPECT_EQ(pieces, (std::vector<std::string>{"▁", "R", "obot", "▁attempt", "s"}));
}

TEST(SentencePiece, MissingFileIsAUserError) {
  EXPECT_THROW(SentencePiece("/nonexistent/spm.model"), std::exception);
}

}  // namespace
}  // namespace cohex::model
