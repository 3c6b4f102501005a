// cohex._cohex, model: a Hugging Face model folder loaded once, classifying and tokenising
// pairs with model::predict and the tokenizer `cohex predict` and `cohex tokenize` use.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/json_fields.h"
#include "core/progress.h"
#include "model/auto.h"
#include "model/pair_io.h"
#include "model/predict.h"
#include "model/runtime.h"
#include "python/bindings.h"

namespace cohex::python {

namespace {

using Pairs = std::vector<std::pair<std::string, std::string>>;

// One loaded folder. Calls on one Model are serialised (the module is not re-entrant);
// different Models run at once.
class Model {
 public:
  Model(const std::string& folder, std::optional<int> threads) {
    static std::once_flag allocator;
    std::call_once(allocator, [] { model::configure_allocator(); });
    // As the CLI's --threads, whose default 0 is every core.
    model::set_threads(threads.value_or(0));
    loaded_ = without_gil([&] { return model::load_pretrained(folder); });
    keys_ = model::prediction_keys(loaded_.model->config());
  }

  // {"probs", "logits" (float32 arrays, one row per pair), "label_index" (int64), "labels"
  // (keys_[label_index]), "model_labels" (the model's own names)}.
  py::dict predict(const Pairs& pairs, int batch_size, int max_length) {
    model::PredictOptions options;
    options.batch_size = batch_size;
    options.max_length = max_length;
    SignalPoll poll;
    options.poll = [&poll] { poll(); };
    std::vector<model::Prediction> out = without_gil([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return model::predict(*loaded_.model, *loaded_.tokenizer, pairs, options);
    });
    const py::ssize_t n = static_cast<py::ssize_t>(out.size());
    const py::ssize_t k = static_cast<py::ssize_t>(loaded_.model->config().id2label.size());
    py::array_t<float> probs({n, k});
    py::array_t<float> logits({n, k});
    py::array_t<int64_t> index(n);
    auto p = probs.mutable_unchecked<2>();
    auto l = logits.mutable_unchecked<2>();
    auto x = index.mutable_unchecked<1>();
    py::list labels;
    py::list model_labels;
    for (py::ssize_t i = 0; i < n; ++i) {
      for (py::ssize_t j = 0; j < k; ++j) {
        p(i, j) = out[i].probs[j];
        l(i, j) = out[i].logits[j];
      }
      x(i) = out[i].label_index;
      labels.append(keys_[out[i].label_index]);
      model_labels.append(out[i].label);
    }
    py::dict d;
    d["probs"] = probs;
    d["logits"] = logits;
    d["label_index"] = index;
    d["labels"] = labels;
    d["model_labels"] = model_labels;
    return d;
  }

  // `cohex tokenize`'s JSON Lines.
  std::string tokenize(const Pairs& pairs, int max_length) {
    return without_gil([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return model::tokenize_pairs_jsonl(*loaded_.tokenizer, pairs, max_length);
    });
  }

  const std::vector<std::string>& keys() const { return keys_; }
  const model::ClassifierConfig& config() const { return loaded_.model->config(); }

 private:
  model::LoadedModel loaded_;
  std::vector<std::string> keys_;
  std::mutex mutex_;
};

}  // namespace

std::string text_pairs_jsonl(const std::string& text, const std::string& source) {
  std::string out;
  for (const auto& r : model::parse_pair_rows(text, source)) {
    OrderedJson j = OrderedJson::object();
    if (!r.task_id.empty()) j["task_id"] = r.task_id;
    if (!r.premise_type.empty()) j["premise_type"] = r.premise_type;
    j["premise"] = r.premise;
    j["hypothesis"] = r.hypothesis;
    out += j.dump(-1, ' ', false, OrderedJson::error_handler_t::replace) + "\n";
  }
  return out;
}

void add_model(py::module_& m) {
  py::class_<Model>(m, "Model")
      .def(py::init<const std::string&, std::optional<int>>(), py::arg("folder"),
           py::arg("threads"))
      .def("predict", &Model::predict, py::arg("pairs"), py::arg("batch_size"),
           py::arg("max_length"))
      .def("tokenize", &Model::tokenize, py::arg("pairs"), py::arg("max_length"))
      .def_property_readonly("keys", &Model::keys)
      .def_property_readonly("model_type", [](const Model& s) { return s.config().model_type; })
      .def_property_readonly("id2label", [](const Model& s) { return s.config().id2label; });
  m.def("set_quiet", &Progress::set_quiet, py::arg("quiet"),
        "Silences the progress lines long calls print on stderr (the CLI's --quiet).");
  m.def("num_threads", &model::num_threads, "LibTorch's intra-op thread count in effect.");
}

}  // namespace cohex::python
