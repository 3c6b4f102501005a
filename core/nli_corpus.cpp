#include "core/nli_corpus.h"

#include <filesystem>
#include <optional>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/labels.h"

namespace cohex {

namespace {

// The first of `names` the record has, or nullptr.
const Json* first_field(const Json& record,
                        std::initializer_list<const char*> names,
                        std::string* found) {
  for (const char* name : names) {
    auto it = record.find(name);
    if (it != record.end()) {
      *found = name;
      return &*it;
    }
  }
  return nullptr;
}

std::string text_field(const Json& record,
                       std::initializer_list<const char*> names,
                       const std::string& where,
                       const char* what) {
  std::string name;
  const Json* v = first_field(record, names, &name);
  if (!v) {
    std::string expected;
    for (const char* n : names)
      expected += (expected.empty() ? "\"" : " or \"") + std::string(n) + "\"";
    throw UserError(where + ": no " + what + " (expected a field " + expected + ")");
  }
  if (!v->is_string()) {
    throw UserError(where + ": field \"" + name + "\" must be a string, got " + v->type_name());
  }
  return v->get<std::string>();
}

}  // namespace

NliCorpus parse_nli_jsonl(const std::string& text, const std::string& source) {
  NliCorpus out;
  const std::string stem = std::filesystem::path(source).filename().string();
  for_each_json_line(text, source, [&](const Json& record, const std::string& where) {
    std::string label_name;
    const Json* label = first_field(record, {"gold_label", "label"}, &label_name);
    if (!label) {
      throw UserError(where + ": no label (expected a field \"gold_label\" or \"label\")");
    }
    if (label->is_number()) {
      throw UserError(where + ": field \"" + label_name +
                      "\" is a number; class numbers differ between NLI exports, so give the "
                      "label as entailment, neutral or contradiction (or e/n/c, E/N/C)");
    }
    if (!label->is_string()) {
      throw UserError(where + ": field \"" + label_name + "\" must be a string, got " +
                      label->type_name());
    }
    const std::string value = label->get<std::string>();
    if (value == "-" || value.empty()) {  // SNLI/MNLI: no consensus among the annotators
      ++out.skipped;
      return;
    }
    const std::optional<Coherence> coherence = coherence_from_label_name(value);
    if (!coherence) {
      throw UserError(where + ": field \"" + label_name + "\" must be entailment, neutral or " +
                      "contradiction (or e/n/c, E/N/C, or \"-\" for no gold label), got \"" +
                      value + "\"");
    }
    PairRecord p;
    p.label = to_string(*coherence);
    p.premise = text_field(record, {"sentence1", "premise"}, where, "premise");
    p.hypothesis = text_field(record, {"sentence2", "hypothesis"}, where, "hypothesis");
    std::string id_name;
    const Json* id = first_field(record, {"pairID", "uid", "task_id", "id"}, &id_name);
    if (id && id->is_string()) {
      p.task_id = "nli:" + id->get<std::string>();
    } else if (id && id->is_number_integer()) {
      p.task_id = "nli:" + std::to_string(id->get<long long>());
    } else {
      // `where` is "SOURCE: line N" (for_each_json_line): the file and its line.
      p.task_id = "nli:" + stem + ":" + where.substr(where.rfind(' ') + 1);
    }
    // A cohex pairs file keeps its task types, so that the recipe can refuse held-out ones.
    auto type = record.find("task_type");
    p.task_type = type != record.end() && type->is_string() ? type->get<std::string>() : "nli";
    out.pairs.push_back(std::move(p));
  });
  if (out.pairs.empty()) {
    throw UserError(source + ": no labelled NLI pairs (" + std::to_string(out.skipped) +
                    " line(s) without a gold label)");
  }
  return out;
}

NliCorpus read_nli_corpus(const std::string& path) {
  return parse_nli_jsonl(read_file(path), path);
}

}  // namespace cohex
