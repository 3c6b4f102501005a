#include "core/suggest.h"

#include <gtest/gtest.h>

namespace cohex {
namespace {

TEST(Suggest, EditDistance) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("quikstart", "quickstart"), 1u);  // an insertion
  EXPECT_EQ(edit_distance("epochs", "epoch"), 1u);          // a deletion
  EXPECT_EQ(edit_distance("trian", "train"), 2u);           // a swap is two substitutions
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("flaw", "lawn"), 2u);
}

TEST(Suggest, ClosestMatchWithinTheLimit) {
  const std::vector<std::string> commands = {"split", "train", "pretrain", "quickstart", "eval"};
  EXPECT_EQ(closest_match("quikstart", commands), "quickstart");
  EXPECT_EQ(closest_match("trian", commands), "train");
  EXPECT_EQ(closest_match("TRAIN", {"train"}), "train");  // case does not count
  EXPECT_EQ(closest_match("evl", commands), "eval");
  // Too far: nothing rather than a guess.
  EXPECT_EQ(closest_match("bananas", commands), "");
  EXPECT_EQ(closest_match("x", {"q"}), "");  // distance 1, but the whole word
  EXPECT_EQ(closest_match("ab", {"cd"}), "");
  // The limit grows with the word: a third of its length.
  EXPECT_EQ(closest_match("--max-trn-pars", {"--max-train-pairs"}), "--max-train-pairs");
  // The nearest wins; a tie goes to the earlier candidate.
  EXPECT_EQ(closest_match("pretrai", commands), "pretrain");
  EXPECT_EQ(closest_match("cat", {"bat", "car"}), "bat");
  // The word itself is not a suggestion.
  EXPECT_EQ(closest_match("train", {"train"}), "");
}

TEST(Suggest, UniquePrefixWhenNothingIsClose) {
  EXPECT_EQ(closest_match("quick", {"split", "quickstart"}), "quickstart");
  EXPECT_EQ(closest_match("pre", {"predict", "pretrain"}), "");  // ambiguous
  EXPECT_EQ(closest_match("qu", {"quickstart"}), "");            // too short to guess from
}

TEST(Suggest, DidYouMean) {
  EXPECT_EQ(did_you_mean("epoch", {"batch_size", "epochs"}, '"'), "; did you mean \"epochs\"?");
  EXPECT_EQ(did_you_mean("--minute", {"--minutes", "--count"}), "; did you mean '--minutes'?");
  EXPECT_EQ(did_you_mean("zzzzzz", {"epochs"}), "");
}

}  // namespace
}  // namespace cohex
