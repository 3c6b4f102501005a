#include "core/strings.h"

#include <gtest/gtest.h>

namespace cohex {
namespace {

TEST(Strings, TrimRemovesOnlyOuterWhitespace) {
  EXPECT_EQ(trim("  put pot in sink \t\n"), "put pot in sink");
  EXPECT_EQ(trim("a  b"), "a  b");
  EXPECT_EQ(trim(" \t "), "");
  EXPECT_EQ(trim(""), "");
}

TEST(Strings, LowerChangesOnlyAsciiLetters) {
  EXPECT_EQ(lower("StoveBurner-4"), "stoveburner-4");
  EXPECT_EQ(lower("caf\xc3\xa9 MUG"), "caf\xc3\xa9 mug");
}

}  // namespace
}  // namespace cohex
