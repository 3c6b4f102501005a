// cohex._cohex, rules: the rule checker over pairs, with `cohex rules`'s output lines.

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "core/pair_record.h"
#include "data/pairs.h"
#include "python/bindings.h"
#include "rules/rule_checker.h"

namespace cohex::python {

namespace {

// `cohex rules`' predictions JSON Lines for `pairs`.
std::string label_pairs(const std::vector<PairRecord>& pairs, bool free_text) {
  rules::RuleCheckOptions options;
  options.free_text = free_text;
  const rules::RuleCheckRun run = rules::check_pairs(pairs, options);
  return rules::format_rule_predictions(pairs, run.results);
}

}  // namespace

void add_rules(py::module_& m) {
  m.def(
      "rules_label_jsonl",
      [](const std::string& pairs_jsonl, bool free_text) {
        return without_gil(
            [&] { return label_pairs(parse_pairs_jsonl(pairs_jsonl, "pairs"), free_text); });
      },
      py::arg("pairs_jsonl"), py::arg("free_text"),
      "`cohex rules` over labelled pairs given as JSON Lines; returns its output lines.");
  m.def(
      "rules_label_file",
      [](const std::string& path, bool free_text) {
        return without_gil(
            [&] { return label_pairs(data::read_pairs_file(path, "data"), free_text); });
      },
      py::arg("path"), py::arg("free_text"),
      "`cohex rules --data PATH`: the pairs of any pairs or triplets file; returns its output "
      "lines.");
}

}  // namespace cohex::python
