#pragma once
// Shared by the train/ tests: the `training` section of the tiny DeBERTa golden file, written as
// split TSVs, and a config for it.

#include <filesystem>
#include <string>
#include <vector>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "tests/testing.h"

namespace cohex::train::test {

/// fixtures_dir()/deberta-v3-tiny.golden.json, parsed.
inline Json golden_deberta() {
  return read_json_file((testing::fixtures_dir() / "deberta-v3-tiny.golden.json").string());
}

/// The golden training examples as pair records (in the file's order).
inline std::vector<PairRecord> golden_training_pairs(const Json& golden) {
  std::vector<PairRecord> pairs;
  int i = 0;
  for (const auto& e : golden.at("training").at("examples")) {
    PairRecord p;
    p.task_id = "golden-" + std::to_string(i++);
    p.task_type = "boil water";
    p.premise_type = "plan";
    p.premise = e.at("premise").get<std::string>();
    p.hypothesis = e.at("hypothesis").get<std::string>();
    p.label = e.at("label").get<std::string>();
    pairs.push_back(p);
  }
  return pairs;
}

/// A config document training the tiny DeBERTa on `train`, validating on `val`, into `out`.
inline Json tiny_config(const std::filesystem::path& train,
                        const std::filesystem::path& val,
                        const std::filesystem::path& out) {
  Json doc;
  doc["model"]["init"] = (testing::fixtures_dir() / "deberta-v3-tiny").string();
  doc["data"]["train"] = train.string();
  doc["data"]["val"] = val.string();
  doc["output_dir"] = out.string();
  // One thread: the tests' machines are shared, and a fixed count keeps runs bit-reproducible.
  doc["train"] = {{"threads", 1}};
  return doc;
}

/// Reads a file's bytes.
inline std::string bytes_of(const std::filesystem::path& p) { return read_file(p); }

}  // namespace cohex::train::test
