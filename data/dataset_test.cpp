// Reading and writing the authors' JSON datasets, and every bad-input case of a triplet file,
// through the library and through the `cohex` binary (exit status 2, one line naming file, record,
// task_id and field).

#include "data/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "core/error.h"
#include "core/file_util.h"
#include "tests/testing.h"

namespace cohex::data {
namespace {
namespace fs = std::filesystem;

Json record(const std::string& task_id) {
  return Json{{"task_id", task_id},
              {"plan_until_failure", {"Move to mug", "Pick up mug"}},
              {"action", "pick up mug"},
              {"observation", {"cup is inside robot gripper"}},
              {"explanation", "Wrong perception: glass and mug"},
              {"label", "E"},
              {"L_plan_exp", "N"},
              {"L_obs_exp", "E"},
              {"comment", "supported by observation"}};
}

// Three valid records; `mutate` edits the array before it is written to RoboFail.json.
std::string write_dataset(const std::function<void(Json&)>& mutate) {
  static fs::path dir = testing::make_temp_dir("dataset");
  Json doc = Json::array({record("boilWater-1_a"), record("warmWater-6_b"), record("cookEgg-2")});
  mutate(doc);
  std::string path = (dir / "RoboFail.json").string();
  write_file_atomic(path, doc.dump(1));
  return path;
}

// The UserError message of reading `path`, or "" if it parsed.
std::string read_error(const std::string& path) {
  try {
    read_triplets_json(path);
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

std::string mutated_error(const std::function<void(Json&)>& mutate) {
  return read_error(write_dataset(mutate));
}

TEST(ReadTriplets, ParsesEveryField) {
  std::string path = write_dataset([](Json& d) {
    d[1].erase("comment");
    d[1]["SRL"] = Json::array({Json{{"failed", Json::array({Json::array({"ARG1", "it"})})}}});
    d[2]["failure_type"] = "dropped";
  });
  auto ts = read_triplets_json(path);
  ASSERT_EQ(ts.size(), 3u);
  EXPECT_EQ(ts[0].task_id, "boilWater-1_a");
  EXPECT_EQ(ts[0].plan_until_failure, (std::vector<std::string>{"Move to mug", "Pick up mug"}));
  EXPECT_EQ(ts[0].action, "pick up mug");
  EXPECT_EQ(ts[0].observation, (std::vector<std::string>{"cup is inside robot gripper"}));
  EXPECT_EQ(ts[0].explanation, "Wrong perception: glass and mug");
  EXPECT_EQ(ts[0].label, "E");
  EXPECT_EQ(ts[0].l_plan_exp, "N");
  EXPECT_EQ(ts[0].l_obs_exp, "E");
  EXPECT_EQ(ts[0].comment.value_or(""), "supported by observation");
  EXPECT_FALSE(ts[1].comment.has_value());
  ASSERT_TRUE(ts[1].srl.has_value());
  EXPECT_EQ((*ts[1].srl)[0]["failed"][0][1], "it");
  EXPECT_EQ(ts[2].extra["failure_type"], "dropped");
  EXPECT_TRUE(ts[0].extra.empty());
}

TEST(WriteTriplets, AuthorsOrderThenExtra) {
  Triplet t;
  t.task_id = "boilWater-x-autogen_dropped_e";
  t.plan_until_failure = {"move to pot"};
  t.action = "move to pot";
  t.observation = {"pot is on top of floor"};
  t.explanation = "pot was dropped by the robot.";
  t.label = "E";
  t.l_plan_exp = "N";
  t.l_obs_exp = "E";
  t.extra["variant"] = 2;
  t.extra["failure_type"] = "dropped";
  fs::path dir = testing::make_temp_dir("write");
  std::string path = (dir / "cf.json").string();
  write_triplets_json(path, {t});
  std::string text = read_file(path);
  EXPECT_EQ(text,
            "[\n {\n  \"task_id\": \"boilWater-x-autogen_dropped_e\",\n"
            "  \"plan_until_failure\": [\n   \"move to pot\"\n  ],\n"
            "  \"action\": \"move to pot\",\n"
            "  \"observation\": [\n   \"pot is on top of floor\"\n  ],\n"
            "  \"explanation\": \"pot was dropped by the robot.\",\n"
            "  \"label\": \"E\",\n  \"L_plan_exp\": \"N\",\n  \"L_obs_exp\": \"E\",\n"
            "  \"failure_type\": \"dropped\",\n  \"variant\": 2\n }\n]");
  auto back = read_triplets_json(path);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].extra, t.extra);
  EXPECT_EQ(format_triplets_json(back), text);
  // Non-ASCII is escaped as Python's json.dump does.
  t.explanation = "caf\xc3\xa9";
  EXPECT_NE(format_triplets_json({t}).find("\"caf\\u00e9\""), std::string::npos);
}

TEST(WriteTriplets, RefusesInvalidAndLeavesNoFile) {
  Triplet t;
  t.task_id = "boilWater-1";
  t.plan_until_failure = {"a"};
  t.observation = {"b"};
  t.label = "E";
  t.l_plan_exp = "Q";
  t.l_obs_exp = "E";
  fs::path dir = testing::make_temp_dir("refuse");
  std::string path = (dir / "out.json").string();
  try {
    write_triplets_json(path, {t});
    FAIL() << "expected UserError";
  } catch (const UserError& e) {
    EXPECT_EQ(std::string(e.what()), path +
                                         ": record 0 (task_id boilWater-1): field "
                                         "\"L_plan_exp\" must be one of E, N, C, got \"Q\"");
  }
  t.l_plan_exp = "N";
  EXPECT_THROW(write_triplets_json(path, {t, t}), UserError);  // duplicate task_id
  t.extra["label"] = "E";
  EXPECT_THROW(write_triplets_json(path, {t}), UserError);  // shadows a standard field
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(RoundTrip, AuthorsFilesAreReproducedByteForByte) {
  const fs::path coexp = testing::coexp_dir();
  for (const char* name : {"RoboFail_generated.json", "RoboFail_generated_w_SRL.json",
                           "CounterFactual_generated.json"}) {
    const std::string path = (coexp / name).string();
    auto triplets = read_triplets_json(path);
    EXPECT_EQ(format_triplets_json(triplets), read_file(path)) << name;
  }
  EXPECT_EQ(read_triplets_json((coexp / "RoboFail_generated.json").string()).size(), 130u);
  EXPECT_EQ(read_triplets_json((coexp / "CounterFactual_generated.json").string()).size(), 620u);
}

// JSON Lines (`cohex datagen --out x.jsonl`) hold the same records as the array, one a line;
// read_triplets_any takes either by content and names the line of a bad record.
TEST(ReadTriplets, JsonLinesHoldTheSameRecordsAsTheArray) {
  const std::string array_path = write_dataset([](Json&) {});
  const std::vector<Triplet> from_array = read_triplets_json(array_path);
  std::string lines;
  for (const Triplet& t : from_array) lines += format_triplet_line(t) + "\n";
  const fs::path dir = testing::make_temp_dir("dataset-lines");
  const std::string path = (dir / "named-like-an-array.json").string();
  write_file_atomic(path, lines);
  EXPECT_EQ(format_triplets_json(read_triplets_any(path)), format_triplets_json(from_array));
  EXPECT_EQ(format_triplets_json(read_triplets_any(array_path)), format_triplets_json(from_array));
  Json bad = record("boilWater-2");
  bad["label"] = "Q";
  write_file_atomic(path, lines + bad.dump() + "\n" + record("cookEgg-2").dump() + "\n");
  EXPECT_EQ(testing::user_error_of([&] { read_triplets_any(path); }),
            path +
                ": line 4 (task_id boilWater-2): field \"label\" must be one of E, N, C, got "
                "\"Q\"");
  write_file_atomic(path, lines + record("cookEgg-2").dump() + "\n");
  EXPECT_EQ(testing::user_error_of([&] { read_triplets_any(path); }),
            path + ": line 4 (task_id cookEgg-2): field \"task_id\" duplicates line 3");
  EXPECT_EQ(
      testing::user_error_of([&] { read_triplets_any((dir / "none.json").string(), "--cf"); }),
      "--cf " + (dir / "none.json").string() + ": no such file");
}

// --- Bad input: a missing or malformed file, a missing or mistyped field, an unknown label,
// an empty list, a duplicate or malformed task_id. ---

TEST(BadInput, MissingFile) {
  fs::path dir = testing::make_temp_dir("missing");
  std::string path = (dir / "nope.json").string();
  EXPECT_EQ(read_error(path), path + ": cannot open file (No such file or directory)");
}

TEST(BadInput, MalformedJson) {
  fs::path dir = testing::make_temp_dir("malformed");
  std::string path = (dir / "RoboFail.json").string();
  write_file_atomic(path, "[{\"task_id\": \"a-1\",]");
  std::string msg = read_error(path);
  EXPECT_EQ(msg.rfind(path + ": malformed JSON at byte ", 0), 0u) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(BadInput, NotAnArrayOfObjects) {
  fs::path dir = testing::make_temp_dir("shape");
  std::string path = (dir / "RoboFail.json").string();
  write_file_atomic(path, "{\"task_id\": \"a-1\"}");
  EXPECT_EQ(read_error(path), path + ": expected a JSON array of records, got object");
  EXPECT_EQ(mutated_error([](Json& d) { d[1] = "text"; }),
            write_dataset([](Json&) {}) + ": record 1: expected a JSON object, got string");
}

TEST(BadInput, MissingField) {
  const std::string p = write_dataset([](Json&) {});
  EXPECT_EQ(mutated_error([](Json& d) { d[1].erase("action"); }),
            p + ": record 1 (task_id warmWater-6_b): field \"action\" is missing");
  EXPECT_EQ(mutated_error([](Json& d) { d[2].erase("L_obs_exp"); }),
            p + ": record 2 (task_id cookEgg-2): field \"L_obs_exp\" is missing");
  EXPECT_EQ(mutated_error([](Json& d) { d[0].erase("task_id"); }),
            p + ": record 0: field \"task_id\" is missing");
  EXPECT_EQ(mutated_error([](Json& d) { d[0].erase("observation"); }),
            p + ": record 0 (task_id boilWater-1_a): field \"observation\" is missing");
}

TEST(BadInput, WronglyTypedField) {
  const std::string p = write_dataset([](Json&) {});
  EXPECT_EQ(mutated_error([](Json& d) { d[1]["plan_until_failure"] = "Move to mug"; }),
            p + ": record 1 (task_id warmWater-6_b): field \"plan_until_failure\" must be a "
                "list of strings, got string");
  EXPECT_EQ(mutated_error([](Json& d) {
              d[1]["observation"] = Json::array({"a", 3});
            }),
            p + ": record 1 (task_id warmWater-6_b): field \"observation\" item 1 must be a "
                "string, got number");
  EXPECT_EQ(mutated_error([](Json& d) { d[2]["explanation"] = nullptr; }),
            p + ": record 2 (task_id cookEgg-2): field \"explanation\" must be a string, got "
                "null");
  EXPECT_EQ(mutated_error([](Json& d) { d[0]["task_id"] = 17; }),
            p + ": record 0: field \"task_id\" must be a string, got number");
  EXPECT_EQ(mutated_error([](Json& d) { d[0]["comment"] = true; }),
            p + ": record 0 (task_id boilWater-1_a): field \"comment\" must be a string, got "
                "boolean");
  EXPECT_EQ(mutated_error([](Json& d) { d[0]["SRL"] = "ARG1"; }),
            p + ": record 0 (task_id boilWater-1_a): field \"SRL\" must be a list, got string");
}

TEST(BadInput, UnknownLabel) {
  const std::string p = write_dataset([](Json&) {});
  EXPECT_EQ(mutated_error([](Json& d) { d[1]["label"] = "Q"; }),
            p + ": record 1 (task_id warmWater-6_b): field \"label\" must be one of E, N, C, "
                "got \"Q\"");
  EXPECT_EQ(mutated_error([](Json& d) { d[2]["L_plan_exp"] = ""; }),
            p + ": record 2 (task_id cookEgg-2): field \"L_plan_exp\" must be one of E, N, C, "
                "got \"\"");
  EXPECT_EQ(mutated_error([](Json& d) { d[0]["L_obs_exp"] = "e"; }),
            p + ": record 0 (task_id boilWater-1_a): field \"L_obs_exp\" must be one of E, N, "
                "C, got \"e\"");
}

TEST(BadInput, EmptyPlanOrObservation) {
  const std::string p = write_dataset([](Json&) {});
  EXPECT_EQ(mutated_error([](Json& d) { d[1]["plan_until_failure"] = Json::array(); }),
            p + ": record 1 (task_id warmWater-6_b): field \"plan_until_failure\" must not be "
                "an empty list");
  EXPECT_EQ(mutated_error([](Json& d) { d[2]["observation"] = Json::array(); }),
            p + ": record 2 (task_id cookEgg-2): field \"observation\" must not be an empty "
                "list");
}

TEST(BadInput, DuplicateTaskId) {
  const std::string p = write_dataset([](Json&) {});
  EXPECT_EQ(mutated_error([](Json& d) { d[2]["task_id"] = "boilWater-1_a"; }),
            p + ": record 2 (task_id boilWater-1_a): field \"task_id\" duplicates record 0");
}

TEST(BadInput, TaskIdWithoutTaskType) {
  const std::string p = write_dataset([](Json&) {});
  EXPECT_EQ(mutated_error([](Json& d) { d[1]["task_id"] = "-6_b"; }),
            p + ": record 1 (task_id -6_b): field \"task_id\" must start with a task type, "
                "e.g. \"boilWater-1\", got \"-6_b\"");
}

// The same errors through the binary: exit status 2 and the one-line message.
TEST(BadInputCli, DataStatsReportsTheRecord) {
  const std::string p = write_dataset([](Json& d) { d[1]["label"] = "Q"; });
  auto r = testing::run_cohex("data stats " + testing::shell_quote(p));
  EXPECT_EQ(r.exit_code, kExitUserError) << r.output;
  EXPECT_EQ(r.output, "cohex: error: " + p +
                          ": record 1 (task_id warmWater-6_b): field \"label\" must be one of "
                          "E, N, C, got \"Q\"\n");
}

TEST(BadInputCli, SplitWritesNothingOnBadInput) {
  fs::path dir = testing::make_temp_dir("cli-split");
  const std::string good = write_dataset([](Json&) {});
  const std::string bad = (dir / "cf.json").string();
  Json doc = Json::array({record("boilWater-1"), record("boilWater-1")});
  write_file_atomic(bad, doc.dump(1));
  const fs::path out = dir / "out";
  auto r = testing::run_cohex("split --rf " + testing::shell_quote(good) + " --cf " +
                              testing::shell_quote(bad) + " --out " +
                              testing::shell_quote(out.string()));
  EXPECT_EQ(r.exit_code, kExitUserError) << r.output;
  EXPECT_NE(r.output.find(bad + ": record 1 (task_id boilWater-1): field \"task_id\" duplicates "
                                "record 0"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));

  auto missing = testing::run_cohex(
      "split --rf " + testing::shell_quote((dir / "none.json").string()) + " --cf " +
      testing::shell_quote(bad) + " --out " + testing::shell_quote(out.string()));
  EXPECT_EQ(missing.exit_code, kExitUserError) << missing.output;
  EXPECT_NE(missing.output.find("none.json: no such file"), std::string::npos) << missing.output;

  fs::path empty_plan = dir / "empty.json";
  Json e = Json::array({record("boilWater-1")});
  e[0]["plan_until_failure"] = Json::array();
  write_file_atomic(empty_plan, e.dump());
  auto r2 = testing::run_cohex("data stats " + testing::shell_quote(empty_plan.string()));
  EXPECT_EQ(r2.exit_code, kExitUserError) << r2.output;
  EXPECT_NE(r2.output.find("record 0 (task_id boilWater-1): field \"plan_until_failure\" must "
                           "not be an empty list"),
            std::string::npos)
      << r2.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(BadInputCli, MalformedJson) {
  fs::path dir = testing::make_temp_dir("cli-malformed");
  fs::path p = dir / "broken.json";
  write_file_atomic(p, "[{\"task_id\": ");
  auto r = testing::run_cohex("data stats " + testing::shell_quote(p.string()));
  EXPECT_EQ(r.exit_code, kExitUserError) << r.output;
  EXPECT_EQ(r.output.rfind("cohex: error: " + p.string() + ": malformed JSON at byte", 0), 0u)
      << r.output;
}

}  // namespace
}  // namespace cohex::data
