#include "train/model_card.h"

#include <fmt/format.h>

#include "core/file_util.h"
#include "core/output_dir.h"
#include "core/run_info.h"

namespace cohex::train {
namespace fs = std::filesystem;

const char kPaperBibtex[] = R"(@inproceedings{pramanick2024multimodal,
  title     = {Multimodal Coherent Explanation Generation of Robot Failures},
  author    = {Pramanick, Pradip and Rossi, Silvia},
  booktitle = {2024 IEEE/RSJ International Conference on Intelligent Robots and Systems (IROS)},
  year      = {2024}
})";

namespace {

// The JSON file `dir/name`, or null when it is missing or unreadable: a model card says what
// is known and leaves out the rest.
Json json_beside(const fs::path& dir, const char* name) {
  const fs::path path = dir / name;
  if (!fs::is_regular_file(path)) return Json();
  try {
    return read_json_file(path.string());
  } catch (const UserError&) {
    return Json();
  }
}

// The value at JSON pointer `at` as text ("" when absent or null; strings without quotes).
std::string text_at(const Json& j, const char* at) {
  const Json::json_pointer pointer(at);
  if (!j.is_object() || !j.contains(pointer) || j.at(pointer).is_null()) return "";
  const Json& v = j.at(pointer);
  return v.is_string() ? v.get<std::string>() : v.dump();
}

// "0.8123" for a number at `at` in `scores`, "–" otherwise.
std::string score_at(const Json& scores, const char* at) {
  const Json::json_pointer pointer(at);
  if (!scores.is_object() || !scores.contains(pointer) || !scores.at(pointer).is_number()) {
    return "–";
  }
  return fmt::format("{:.4f}", scores.at(pointer).get<double>());
}

// The data files and the recipe of run_info.json's config.
std::string training_section(const Json& info) {
  const Json& c = info.is_object() ? info.value("config", Json()) : Json();
  std::string md;
  const std::string init = text_at(c, "/model/init");
  md += "## Base model\n\n" + (init.empty() ? std::string("Not recorded.") : "`" + init + "`") +
        "\n\n## Training data\n\n";
  for (const char* split : {"train", "val", "test"}) {
    const std::string path = text_at(c, (std::string("/data/") + split).c_str());
    if (!path.empty()) md += fmt::format("- {}: `{}`\n", split, path);
  }
  md += "\n## Training recipe\n\n";
  for (const char* key : {"/train/epochs", "/train/batch_size", "/train/learning_rate",
                          "/train/scheduler", "/train/warmup_steps", "/train/weight_decay",
                          "/train/label_smoothing", "/train/max_grad_norm", "/train/seed",
                          "/train/bf16", "/model/max_length", "/model/dropout"}) {
    const std::string value = text_at(c, key);
    if (!value.empty()) md += fmt::format("- {}: {}\n", std::string(key + 1), value);
  }
  md += "\n";
  const std::string command = text_at(info, "/command");
  if (!command.empty()) md += "Trained with `" + command + "`.\n";
  const std::string version = text_at(info, "/cohex_version");
  if (!version.empty()) {
    md += fmt::format("Trained by cohex {} (commit {}).\n", version, text_at(info, "/git_commit"));
  }
  return md + "\n";
}

// metrics.json's best and final models: validation and test scores.
std::string results_section(const Json& metrics) {
  std::string md =
      "## Results\n\n"
      "| model | step | val macro-F1 | val accuracy | test macro-F1 | test accuracy | "
      "test unseen macro-F1 |\n|---|---|---|---|---|---|---|\n";
  for (const char* which : {"best", "final"}) {
    const Json& m = metrics.value(which, Json());
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", which, text_at(m, "/step"),
                      score_at(m, "/val/macro_f1"), score_at(m, "/val/accuracy"),
                      score_at(m, "/test/macro_f1"), score_at(m, "/test/accuracy"),
                      score_at(m, "/test/unseen/macro_f1"));
  }
  const std::string select = text_at(metrics, "/select_best");
  if (!select.empty()) md += "\nThe best model is chosen by " + select + ".\n";
  return md + "\n";
}

}  // namespace

std::optional<fs::path> training_run_of(const fs::path& model_dir) {
  const fs::path dir = without_trailing_separator(model_dir);
  for (const fs::path& candidate : {dir, dir.parent_path()}) {
    if (!candidate.empty() && output_dir_owner(candidate) == "train") return candidate;
  }
  return std::nullopt;
}

std::string model_card(const Json& config,
                       const fs::path& source,
                       const std::optional<fs::path>& run) {
  const std::string type = text_at(config, "/model_type");
  std::string labels;
  if (config.contains("id2label") && config.at("id2label").is_object()) {
    for (const auto& [id, name] : config.at("id2label").items()) {
      labels += fmt::format("{}{}: {}", labels.empty() ? "" : ", ", id,
                            name.is_string() ? name.get<std::string>() : name.dump());
    }
  }
  std::string md = fmt::format(
      "---\nlibrary_name: transformers\npipeline_tag: text-classification\ntags:\n- cohex\n"
      "- coherence\n- robot-failure-explanation\n---\n\n"
      "# {}\n\n"
      "A {} sequence-pair classifier of the coherence of robot-failure explanations "
      "(premise: the robot's plan or observations; hypothesis: the explanation), labels {}. "
      "Exported by cohex {} (commit {}) from `{}`; config.json follows Transformers {}.\n\n",
      without_trailing_separator(run ? *run : source).filename().string(),
      type.empty() ? "Transformers" : type, labels.empty() ? "as config.json's id2label" : labels,
      version(), git_commit(), source.string(), kTransformersFormatVersion);
  if (run) {
    md += training_section(json_beside(*run, "run_info.json"));
    const Json metrics = json_beside(*run, "metrics.json");
    if (metrics.is_object()) md += results_section(metrics);
  } else {
    md +=
        "No cohex training run was found beside the exported folder: the base model, data, "
        "recipe and scores are not known.\n\n";
  }
  return md + "## Citation\n\n```bibtex\n" + kPaperBibtex + "\n```\n";
}

}  // namespace cohex::train
