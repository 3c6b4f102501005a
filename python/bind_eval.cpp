// cohex._cohex, eval: `cohex eval --predictions` into a report folder, and report.md's tables
// of a report.json document.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "eval/report.h"
#include "eval/run_eval.h"
#include "python/bindings.h"

namespace cohex::python {

namespace {

// `cohex eval --data DATA --predictions PREDICTIONS --out OUT [--train ...]
// [--unseen-task-types ...] [--rules-first]`; the report is OUT/report.json.
void eval_report(const std::string& data,
                 const std::string& predictions,
                 const std::string& out,
                 const std::vector<std::string>& train,
                 const std::optional<std::vector<std::string>>& unseen,
                 bool rules_first,
                 const std::string& system_name,
                 bool force) {
  eval::EvalCommandOptions o;
  o.data_path = data;
  o.predictions_path = predictions;
  o.out_dir = out;
  o.train_paths = train;
  o.unseen_task_types = unseen;
  o.rules_first = rules_first;
  o.system_name = system_name;
  o.force = force;
  eval::run_eval(o, "python: cohex.eval.report");
}

// report.md of a report.json document: `system_name` names our row, `test_set` the evaluated
// data; the paper's rows are shown when `paper_split` says that data is the paper's test split.
std::string tables_markdown(const std::string& report_json,
                            const std::string& system_name,
                            bool paper_split,
                            const std::string& test_set) {
  const Json doc = parse_json(report_json, "report");
  eval::ReportInfo info;
  info.system_name = system_name;
  info.paper_split = paper_split;
  info.data_source = test_set;
  info.test_set = test_set;
  return eval::report_markdown(eval::parse_report_json(doc, "report"), info);
}

}  // namespace

void add_eval(py::module_& m) {
  m.def(
      "eval_report",
      [](const std::string& data, const std::string& predictions, const std::string& out,
         const std::vector<std::string>& train,
         const std::optional<std::vector<std::string>>& unseen, bool rules_first,
         const std::string& system_name, bool force) {
        without_gil([&] {
          eval_report(data, predictions, out, train, unseen, rules_first, system_name, force);
        });
      },
      py::arg("data"), py::arg("predictions"), py::arg("out"), py::arg("train"), py::arg("unseen"),
      py::arg("rules_first"), py::arg("system_name"), py::arg("force"),
      "`cohex eval --predictions`: writes the report folder `out`.");
  m.def("tables_markdown", &tables_markdown, py::arg("report_json"), py::arg("system_name"),
        py::arg("paper_split"), py::arg("test_set"),
        "report.md's tables of a report.json document.");
}

}  // namespace cohex::python
