#include "core/json_fields.h"

#include <gtest/gtest.h>

#include <vector>

namespace cohex {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const UserError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ForEachJsonLine, SkipsBlankLinesAndABomAndNamesEachLine) {
  std::vector<std::string> wheres;
  std::vector<int> values;
  for_each_json_line("\xEF\xBB\xBF{\"v\": 1}\n\n  \r\n{\"v\": 2}\r\n{\"v\": 3}", "p.jsonl",
                     [&](const Json& record, const std::string& where) {
                       values.push_back(record.at("v").get<int>());
                       wheres.push_back(where);
                     });
  EXPECT_EQ(values, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(wheres,
            (std::vector<std::string>{"p.jsonl: line 1", "p.jsonl: line 4", "p.jsonl: line 5"}));
}

TEST(ForEachJsonLine, RefusesAMalformedLineOrOneThatIsNotAnObject) {
  auto noop = [](const Json&, const std::string&) {};
  EXPECT_NE(message_of([&] {
              for_each_json_line("{}\n{\"a\": }\n", "p.jsonl", noop);
            }).find("p.jsonl: line 2: malformed JSON"),
            std::string::npos);
  EXPECT_EQ(message_of([&] { for_each_json_line("{}\n[1, 2]\n", "p.jsonl", noop); }),
            "p.jsonl: line 2: expected a JSON object");
}

// nlohmann reports a number no double holds as out_of_range, not as a parse error; both are the
// file's fault (every JSON fuzz target found it within seconds).
TEST(ParseJson, ANumberOutOfRangeIsAUserError) {
  EXPECT_NE(message_of([] {
              parse_json("{\"epochs\": 1e309}", "t.json");
            }).find("t.json: a number in the JSON is out of range"),
            std::string::npos);
  Json doc = Json::object();
  EXPECT_NE(message_of([&] {
              apply_override(&doc, "train.epochs=1e309");
            }).find("--set train.epochs=1e309: the number is out of range"),
            std::string::npos);
}

// A dataset record's string field: read, or an error naming the field and what it got.
// An integer key takes an integer in its type's range or a float without a fraction inside it;
// 1e30 for an int was a cast outside the range (undefined behaviour, UBSan via
// fuzz/model_config_fuzz.cpp) and 2^32 + 1 wrapped to 1.
TEST(JsonFields, AnIntegerKeyRefusesNumbersItsTypeCannotHold) {
  auto read = [](const Json& value) {
    const Json doc = {{"n", value}};  // JsonFields keeps a reference
    JsonFields f(doc, "c.json");
    int n = 0;
    f.get("n", &n);
    return n;
  };
  EXPECT_EQ(read(1e3), 1000);
  EXPECT_EQ(read(-7), -7);
  for (const Json& bad : {Json(1e30), Json(4294967297LL), Json(2.5), Json(-1e300)}) {
    EXPECT_NE(message_of([&] { read(bad); }).find("c.json: key \"n\" must be an integer from"),
              std::string::npos)
        << bad.dump();
  }
  const Json doc = {{"u", -1}};
  JsonFields f(doc, "c.json");
  unsigned u = 0;
  EXPECT_NE(message_of([&] { f.get("u", &u); }).find("must be an integer from 0"),
            std::string::npos);
}

}  // namespace
}  // namespace cohex
