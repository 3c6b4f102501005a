#include "core/json_record.h"

#include <gtest/gtest.h>

#include "tests/testing.h"

namespace cohex {
namespace {

using testing::user_error_of;

TEST(JsonRecord, ReadsEachTypeAndNamesTheFieldWhenItIsMissingOrOfAnotherType) {
  const Json r = {{"action", "pick up mug"}, {"label", 3}, {"ok", true}, {"plan", {1, 2}}};
  const std::string w = "f.json: record 0";
  EXPECT_EQ(record::string_field(r, "action", w), "pick up mug");
  EXPECT_EQ(record::int_field(r, "label", w), 3);
  EXPECT_TRUE(record::optional_bool(r, "ok", false, w));
  EXPECT_FALSE(record::optional_bool(r, "absent", false, w));
  EXPECT_EQ(record::array_field(r, "plan", w).size(), 2u);
  EXPECT_EQ(record::optional_string(r, "absent", w), "");
  EXPECT_EQ(user_error_of([&] { record::string_field(r, "task_id", w); }),
            "f.json: record 0: field \"task_id\" is missing");
  EXPECT_EQ(user_error_of([&] { record::string_field(r, "label", w); }),
            "f.json: record 0: field \"label\" must be a string, got number");
  EXPECT_EQ(user_error_of([&] { record::int_field(r, "action", w); }),
            "f.json: record 0: field \"action\" must be an integer, got string");
  EXPECT_EQ(user_error_of([&] { record::optional_bool(r, "action", false, w); }),
            "f.json: record 0: field \"action\" must be true or false, got string");
  EXPECT_EQ(user_error_of([&] { record::array_field(r, "ok", w); }),
            "f.json: record 0: field \"ok\" must be an array, got boolean");
}

}  // namespace
}  // namespace cohex
