#pragma once
// The per-class F1 and macro-F1 published in the paper, printed beside cohex's own numbers.

#include <array>
#include <string>
#include <vector>

#include "core/labels.h"

namespace cohex::eval {

/// Where the numbers below come from.
constexpr const char* kPaperCitation = "Pramanick & Rossi, IROS 2024, Tables I–IV";

/// One system's row of a paper table.
struct PaperRow {
  std::string system;                    // the system's name as the paper prints it
  std::array<double, kNumCoherence> f1;  // F1 of ⊥, ⊨, ⊭ (C, E, N: Coherence's order)
  double macro_f1;                       // the paper's macro-F1 column
};

/// One table of the paper and the evaluation subset it reports on.
struct PaperTable {
  std::string subset;          // report subset name: "all", "plan", "observation", "unseen"
  std::string table;           // "Table I", ...
  std::string description;     // what the table evaluates, in cohex's words
  std::vector<PaperRow> rows;  // systems in the paper's row order
};

/// Tables I–IV of the paper, in order. Values are as published (two decimals).
const std::vector<PaperTable>& paper_tables();

/// The paper table for a subset name, or nullptr (the `triplet` subset has none).
const PaperTable* paper_table_for(const std::string& subset);

/// The row of `system` in `table` (exact name match), or nullptr.
const PaperRow* paper_row(const PaperTable& table, const std::string& system);

/// Whether the paper's rows compare with numbers on `test_path`: the file is, byte for byte, the
/// authors' preprocessed test.csv (by SHA-256, wherever it was copied). A `cohex split` of the
/// authors' two datasets with the paper's seed and sizes writes that same file, so such a split
/// counts too; generated data, another seed or any filtered copy is another test set.
bool is_paper_test_split(const std::string& test_path);

/// The one line every report prints instead of the paper's rows beside a test set that is not
/// the paper's split: "paper rows not shown: this test set is not the paper's split (`test_set`,
/// n = `n`)", `test_set` in words ("generated data") or the file's path.
std::string paper_rows_absent_line(const std::string& test_set, long long n);

/// The name of the paper's own system ("Ours", DeBERTa-v3-base-NLI fine-tuned).
constexpr const char* kPaperOursSystem = "Ours";

}  // namespace cohex::eval
