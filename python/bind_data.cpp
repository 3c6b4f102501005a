// cohex._cohex, data: any file cohex reads as JSON text (the package parses it into dicts), and
// the paper split as `cohex split` makes it.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/pair_record.h"
#include "core/paths.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "data/split.h"
#include "python/bindings.h"

namespace cohex::python {

namespace {

// (kind, text, lines): what `path` holds, told by its content as every reader does, and its
// records as JSON text: one document, or JSON Lines when `lines`.
std::tuple<std::string, std::string, bool> read_any(const std::string& path) {
  check_exists(path, "");
  const std::string text = read_file(path);
  const FileKind kind = sniff_file_kind(text);
  switch (kind) {
    case FileKind::kTripletsArray:
    case FileKind::kTripletsLines:
      return {"triplets", data::format_triplets_json(data::parse_triplets_any(text, path)), false};
    case FileKind::kPairsJsonl:
    case FileKind::kSplitTsv:
      return {"pairs", format_pairs_jsonl(parse_labelled_pairs(text, path)), true};
    case FileKind::kTextPairsJsonl:
    case FileKind::kTwoColumnTsv:
      return {"text_pairs", text_pairs_jsonl(text, path), true};
    case FileKind::kPredictions:
      return {"predictions", text, true};
    case FileKind::kEpisodes:
      return {"episodes", text, false};
    case FileKind::kEvalReport:
      return {"eval_report", text, false};
    default:
      throw UserError(wrong_kind_message(
          path, kind, "",
          "triplets, pairs (a split TSV or JSON Lines), predictions JSON Lines, episodes or a "
          "report.json"));
  }
}

// `cohex split` into `out_dir`; returns the three parts as pairs JSON Lines.
std::tuple<std::string, std::string, std::string> split(const std::string& rf,
                                                        const std::string& cf,
                                                        uint32_t seed,
                                                        const std::vector<std::string>& unseen,
                                                        double test_size,
                                                        double val_size,
                                                        const std::string& out_dir,
                                                        bool force) {
  data::SplitFilesOptions options;
  options.robofail_path = resolve_coexp_path(rf, "rf");
  options.counterfactual_path = resolve_coexp_path(cf, "cf");
  options.out_dir = out_dir;
  options.force = force;
  options.pairs.unseen_task_types = unseen;
  options.split.seed = seed;
  options.split.test_size = test_size;
  options.split.val_size = val_size;
  const data::PairSplit s = data::write_split_files(options);
  return {format_pairs_jsonl(s.train), format_pairs_jsonl(s.val), format_pairs_jsonl(s.test)};
}

}  // namespace

void add_data(py::module_& m) {
  m.def("read_any", &read_any, py::arg("path"),
        "(kind, JSON text, is JSON Lines) of any file cohex reads, told by its content.");
  m.def("paper_unseen_task_types", [] { return data::kPaperUnseenTaskTypes; });
  m.def("split", &split, py::arg("rf"), py::arg("cf"), py::arg("seed"), py::arg("unseen"),
        py::arg("test_size"), py::arg("val_size"), py::arg("out_dir"), py::arg("force"),
        "`cohex split`: writes out_dir/{train,val,test}.csv; returns them as pairs JSON Lines.");
  m.def(
      "write_pairs",
      [](const std::string& jsonl, const std::string& path) {
        write_pairs_tsv(path, parse_pairs_jsonl(jsonl, "pairs"));
      },
      py::arg("pairs_jsonl"), py::arg("path"),
      "Labelled pairs (JSON Lines) written atomically as a split TSV.");
  m.def(
      "write_triplets",
      [](const std::string& json, const std::string& path) {
        const auto triplets = data::parse_triplets_json(json, "triplets");
        const bool lines = path.size() >= 6 && path.compare(path.size() - 6, 6, ".jsonl") == 0;
        lines ? data::write_triplets_jsonl(path, triplets)
              : data::write_triplets_json(path, triplets);
      },
      py::arg("triplets_json"), py::arg("path"),
      "Triplets (a JSON array) written atomically as `cohex datagen` writes them: the authors' "
      "JSON array, or JSON Lines for a path ending in .jsonl.");
}

}  // namespace cohex::python
