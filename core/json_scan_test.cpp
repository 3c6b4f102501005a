#include "core/json_scan.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace cohex {
namespace {

std::vector<std::pair<size_t, char>> brackets(const std::string& text,
                                              size_t begin = 0,
                                              size_t stop_after = 100) {
  std::vector<std::pair<size_t, char>> found;
  for_each_json_bracket(text, begin, [&](size_t i, char c) {
    found.emplace_back(i, c);
    return found.size() < stop_after;
  });
  return found;
}

TEST(JsonScan, BracketsInsideStringsAndEscapedQuotesDoNotCount) {
  // {"a": "[{\"}", "b": [1]}: the brackets of the first string, and its escaped quote, are text.
  const std::string text = R"({"a": "[{\"}", "b": [1]})";
  const std::vector<std::pair<size_t, char>> want = {{0, '{'}, {20, '['}, {22, ']'}, {23, '}'}};
  EXPECT_EQ(brackets(text), want);
}

TEST(JsonScan, StartsAtBeginAndStopsWhenTold) {
  const std::string text = "x{[]}{}";
  const std::vector<std::pair<size_t, char>> from_five = {{5, '{'}, {6, '}'}};
  EXPECT_EQ(brackets(text, 5), from_five);
  const std::vector<std::pair<size_t, char>> first_two = {{1, '{'}, {2, '['}};
  EXPECT_EQ(brackets(text, 0, 2), first_two);
  // Unbalanced and unterminated text is scanned as far as it goes.
  const std::vector<std::pair<size_t, char>> open = {{0, ']'}, {1, '['}};
  EXPECT_EQ(brackets("][\"{"), open);
}

}  // namespace
}  // namespace cohex
