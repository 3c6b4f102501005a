// The request decoder (serve/request.h): typed requests from good bodies, and for bad ones the
// status, the CLI's words and the field.

#include "serve/request.h"

#include <gtest/gtest.h>

namespace cohex::serve {
namespace {

TEST(ServeRequest, DecodesPairsAndOptions) {
  auto d = decode_classify(
      R"({"pairs": [{"premise": "p", "hypothesis": "h", "premise_type": "plan"},
                    {"premise": "q", "hypothesis": "i"}], "rules_first": true, "free_text": true})",
      {});
  ASSERT_TRUE(d.value) << d.error.error;
  ASSERT_EQ(d.value->pairs.size(), 2u);
  EXPECT_EQ(d.value->pairs[0].premise, "p");
  EXPECT_EQ(d.value->pairs[0].hypothesis, "h");
  EXPECT_EQ(d.value->pairs[0].premise_type, "plan");
  EXPECT_EQ(d.value->pairs[1].premise_type, "");
  EXPECT_TRUE(d.value->rules_first);
  EXPECT_TRUE(d.value->free_text);
}

TEST(ServeRequest, RefusalsNameStatusAndField) {
  DecodeLimits limits;
  limits.max_pairs = 1;
  struct Case {
    const char* body;
    int status;
    const char* field;
    const char* error;  // a part of the message
  };
  const Case cases[] = {
      {"", 400, "", "malformed JSON"},
      {"\"text\"", 400, "", "expected a JSON object, got string"},
      {R"({"pairs": "x"})", 400, "pairs", "must be an array"},
      {R"({"pairs": [{"premise": "p", "hypothesis": "h", "premise_type": "scene"}]})", 400,
       "pairs[0].premise_type", "\"plan\" or \"observation\""},
      {R"({"pairs": [{"premise": "p", "hypothesis": "h"}], "free_text": true})", 400, "free_text",
       "give both"},
      {R"({"pairs": [{"premise": "p", "hypothesis": "h"}], "pair": 1})", 400, "pair",
       "unknown key \"pair\""},
      {R"({"pairs": [{"premise": "p", "hypothesis": "h"}, {"premise": "p", "hypothesis": "h"}]})",
       413, "pairs", "--max-pairs"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.body);
    auto d = decode_classify(c.body, limits);
    ASSERT_FALSE(d.value);
    EXPECT_EQ(d.error.status, c.status);
    EXPECT_EQ(d.error.field, c.field);
    EXPECT_NE(d.error.error.find(c.error), std::string::npos) << d.error.error;
    EXPECT_EQ(d.error.error.rfind("request", 0), 0u) << d.error.error;
  }
}

TEST(ServeRequest, DeepNestingIsRefusedBeforeParsing) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_EQ(json_depth(deep), 100000);
  EXPECT_EQ(json_depth(R"({"a": "[[[[", "b": [1, {"c": 2}]})"), 3);
  auto d = decode_classify(deep, {});
  ASSERT_FALSE(d.value);
  EXPECT_EQ(d.error.status, 400);
  EXPECT_NE(d.error.error.find("nested deeper than 64"), std::string::npos);
  EXPECT_FALSE(decode_explain(deep, {}).value);
}

TEST(ServeRequest, ExplainErrorsNameTheEpisodeField) {
  auto d = decode_explain(R"({"task": "boil water"})", {});
  ASSERT_FALSE(d.value);
  EXPECT_EQ(d.error.status, 400);
  EXPECT_FALSE(d.error.field.empty());
  auto wrapped = decode_explain(R"({"episode": {"task": "boil water"}, "free_text": true})", {});
  ASSERT_FALSE(wrapped.value);
  EXPECT_EQ(wrapped.error.field, "free_text");
  EXPECT_NE(wrapped.error.error.find("give both"), std::string::npos);
}

}  // namespace
}  // namespace cohex::serve
