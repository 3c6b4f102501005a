// MLM masking statistics: the share of tokens chosen and the 80/10/10 split match
// BERT's recipe over a large batch, special tokens and padding are never chosen, whole words
// are chosen together, and masks depend only on (seed, step).

#include "train/masking.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

namespace cohex::train {
namespace {

constexpr int64_t kMaskId = 999;
constexpr int64_t kVocab = 1000;

// [rows, seq] ids in [10, 900) with the first and last column special (not maskable).
struct Inputs {
  torch::Tensor ids, maskable, words;
};
Inputs make_inputs(int64_t rows, int64_t seq, int64_t pieces_per_word = 1) {
  Inputs in;
  in.ids = torch::randint(10, 900, {rows, seq}, torch::kInt64);
  in.maskable = torch::ones({rows, seq}, torch::kBool);
  in.maskable.select(/*dim=*/1, 0).fill_(false);
  in.maskable.select(/*dim=*/1, seq - 1).fill_(false);
  in.words = torch::full({rows, seq}, -1, torch::kInt64);
  for (int64_t j = 1; j < seq - 1; ++j) {
    in.words.select(/*dim=*/1, j).fill_((j - 1) / pieces_per_word);
  }
  return in;
}

TEST(Masking, ChosenShareAndEightyTenTenSplit) {
  torch::manual_seed(0);
  Inputs in = make_inputs(200, 102);
  at::Generator gen = masking_generator(7, 0);
  MaskedTokens m =
      mask_tokens(in.ids, in.maskable, in.words, MaskingOptions{}, kMaskId, kVocab, gen);
  const torch::Tensor chosen = m.labels.ne(-100);
  const double maskable = in.maskable.sum().item<double>();  // 20000
  const double n = chosen.sum().item<double>();
  // Binomial(20000, 0.15): sd ≈ 50, so ±300 is six sd.
  EXPECT_NEAR(n / maskable, 0.15, 0.015);
  EXPECT_FALSE((chosen & in.maskable.logical_not()).any().item<bool>());
  EXPECT_TRUE(m.labels.index({chosen}).equal(in.ids.index({chosen})));
  const torch::Tensor as_mask = m.input_ids.eq(kMaskId) & chosen;
  const torch::Tensor same = m.input_ids.eq(in.ids) & chosen;
  const double share_mask = as_mask.sum().item<double>() / n;
  const double share_same = same.sum().item<double>() / n;
  EXPECT_NEAR(share_mask, 0.8, 0.03);
  // "Unchanged" also counts the random draws that hit the original id (1 in 1000).
  EXPECT_NEAR(share_same, 0.1, 0.02);
  EXPECT_NEAR(1.0 - share_mask - share_same, 0.1, 0.02);
  // Nothing outside the chosen tokens changed.
  EXPECT_TRUE(
      m.input_ids.index({chosen.logical_not()}).equal(in.ids.index({chosen.logical_not()})));
}

TEST(Masking, SameSeedAndStepSameMasksOtherStepOtherMasks) {
  torch::manual_seed(1);
  Inputs in = make_inputs(8, 40);
  auto draw = [&](uint64_t seed, uint64_t step) {
    at::Generator gen = masking_generator(seed, step);
    return mask_tokens(in.ids, in.maskable, in.words, MaskingOptions{}, kMaskId, kVocab, gen);
  };
  MaskedTokens a = draw(3, 5), b = draw(3, 5), c = draw(3, 6), d = draw(4, 5);
  EXPECT_TRUE(a.input_ids.equal(b.input_ids));
  EXPECT_TRUE(a.labels.equal(b.labels));
  EXPECT_FALSE(a.labels.equal(c.labels));
  EXPECT_FALSE(a.labels.equal(d.labels));
}

TEST(Masking, WholeWordsAreChosenTogether) {
  torch::manual_seed(2);
  Inputs in = make_inputs(50, 62, /*pieces_per_word=*/3);  // 20 words of 3 pieces per row
  MaskingOptions options;
  options.whole_word = true;
  at::Generator gen = masking_generator(11, 0);
  MaskedTokens m = mask_tokens(in.ids, in.maskable, in.words, options, kMaskId, kVocab, gen);
  const torch::Tensor chosen = m.labels.ne(-100);
  // Per row and word, either all three pieces are chosen or none.
  const torch::Tensor per_word = chosen.narrow(/*dim=*/1, 1, 60).reshape({50, 20, 3}).sum(2);
  EXPECT_TRUE((per_word.eq(0) | per_word.eq(3)).all().item<bool>());
  const double share = per_word.eq(3).sum().item<double>() / 1000.0;
  EXPECT_NEAR(share, 0.15, 0.05);
  EXPECT_FALSE(chosen.select(/*dim=*/1, 0).any().item<bool>());
}

TEST(Masking, ABatchAlwaysHasATarget) {
  Inputs in = make_inputs(1, 4);  // two maskable tokens
  MaskingOptions options;
  options.probability = 1e-9;
  at::Generator gen = masking_generator(0, 0);
  MaskedTokens m = mask_tokens(in.ids, in.maskable, in.words, options, kMaskId, kVocab, gen);
  EXPECT_EQ(m.labels.ne(-100).sum().item<int64_t>(), 1);
  EXPECT_NE(m.labels[0][1].item<int64_t>(), -100);  // the first maskable token
}

}  // namespace
}  // namespace cohex::train
