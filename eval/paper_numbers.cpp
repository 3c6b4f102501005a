#include "eval/paper_numbers.h"

#include <fmt/format.h>

#include <filesystem>

#include "core/sha256.h"

namespace cohex::eval {

const std::vector<PaperTable>& paper_tables() {
  // Pramanick & Rossi, IROS 2024, Tables I–IV: F1 for ⊥ / ⊨ / ⊭ and macro-F1. Table I has the
  // two zero-shot NLI baselines too; Tables II–IV list only the fine-tuned systems.
  static const std::vector<PaperTable> tables = {
      {"all",
       "Table I",
       "all test pairs",
       {{"RoBERTa-large-MNLI", {0.26, 0.11, 0.49}, 0.29},
        {"DeBERTa-v3-base-NLI", {0.24, 0.03, 0.42}, 0.23},
        {"DeBERTa-v3-base", {0.58, 0.58, 0.84}, 0.67},
        {"BERT", {0.58, 0.56, 0.81}, 0.65},
        {"Ours", {0.87, 0.85, 0.91}, 0.87}}},
      {"plan",
       "Table II",
       "plan pairs (premise = the robot's plan)",
       {{"DeBERTa-v3-base", {0.38, 0.42, 0.91}, 0.57},
        {"BERT", {0.42, 0.45, 0.85}, 0.57},
        {"Ours", {0.81, 0.84, 0.94}, 0.86}}},
      {"observation",
       "Table III",
       "observation pairs (premise = the robot's observation)",
       {{"DeBERTa-v3-base", {0.68, 0.66, 0.67}, 0.67},
        {"BERT", {0.67, 0.63, 0.71}, 0.67},
        {"Ours", {0.90, 0.85, 0.84}, 0.86}}},
      {"unseen",
       "Table IV",
       "task types unseen in training (make salad, warm water, store egg)",
       {{"DeBERTa-v3-base", {0.32, 0.36, 0.49}, 0.39},
        {"BERT", {0.24, 0.35, 0.29}, 0.30},
        {"Ours", {0.52, 0.61, 0.66}, 0.59}}},
  };
  return tables;
}

const PaperTable* paper_table_for(const std::string& subset) {
  for (const PaperTable& t : paper_tables()) {
    if (t.subset == subset) return &t;
  }
  return nullptr;
}

const PaperRow* paper_row(const PaperTable& table, const std::string& system) {
  for (const PaperRow& r : table.rows) {
    if (r.system == system) return &r;
  }
  return nullptr;
}

bool is_paper_test_split(const std::string& test_path) {
  // The authors' preprocessed/test.csv, as data/coexp.sha256 lists it.
  constexpr const char* kAuthorsTestSha256 =
      "08faaea83d94e3caeee55879205afc04f4d743fc5b968ad5ff5abaf6ccb150a0";
  return std::filesystem::is_regular_file(test_path) &&
         sha256_file_hex(test_path) == kAuthorsTestSha256;
}

std::string paper_rows_absent_line(const std::string& test_set, long long n) {
  return fmt::format("paper rows not shown: this test set is not the paper's split ({}, n = {})",
                     test_set, n);
}

}  // namespace cohex::eval
