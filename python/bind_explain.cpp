// cohex._cohex, explain: `cohex explain` of one episode into its folder (explanation.json,
// explanation.svg, explanation.html), which the package reads back.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "explain/run_explain.h"
#include "python/bindings.h"

namespace cohex::python {

void add_explain(py::module_& m) {
  m.def(
      "explain",
      [](const std::string& episode, const std::string& model, const std::string& out, int index,
         int max_length, bool rules_first, bool free_text, bool key_frames_only,
         bool fallback_single, bool search_after_failure, int max_attempts, double min_margin,
         bool force) {
        explain::ExplainOptions o;
        o.episode = episode;
        o.model = model;
        o.out = out;
        o.index = index;
        o.max_length = max_length;
        o.rules_first = rules_first;
        o.rules_free_text = free_text;
        o.refine.key_frames_only = key_frames_only;
        o.refine.fallback_single = fallback_single;
        o.refine.search_after_failure = search_after_failure;
        o.refine.max_attempts = max_attempts;
        o.refine.min_margin = min_margin;
        o.force = force;
        const explain::ExplainSummary s = without_gil([&] { return explain::run_explain(o); });
        py::dict d;
        d["found"] = s.found;
        d["outcome"] = s.outcome;
        d["verdict"] = s.verdict;
        d["text"] = s.text;
        d["reason"] = s.reason;
        d["warning"] = s.warning;
        d["classifications"] = s.classifications;
        return d;
      },
      py::arg("episode"), py::arg("model"), py::arg("out"), py::arg("index"), py::arg("max_length"),
      py::arg("rules_first"), py::arg("free_text"), py::arg("key_frames_only"),
      py::arg("fallback_single"), py::arg("search_after_failure"), py::arg("max_attempts"),
      py::arg("min_margin"), py::arg("force"),
      "`cohex explain` of one episode into the folder `out`; returns its summary.");
}

}  // namespace cohex::python
