#include "explain/run_explain.h"

#include "core/error.h"
#include "core/file_util.h"
#include "core/output_dir.h"
#include "core/progress.h"
#include "explain/model_classifier.h"
#include "explain/render.h"

namespace cohex::explain {

ExplainSummary run_explain(const ExplainOptions& options) {
  if (options.max_length < 0) throw UserError("--max-length must be 0 (none) or positive");
  OutputDirRule rule;
  rule.command = "explain";
  rule.force = options.force;
  rule.inputs = {options.episode, options.model};
  // Before the model is loaded, so that a refused folder costs nothing.
  check_output_dir(options.out, rule);
  // The episode first: a bad file fails fast, before the model is loaded.
  Episode ep = read_episode(options.episode, options.index);
  model::PredictOptions predict;
  predict.batch_size = 1;
  predict.max_length = options.max_length;
  ModelClassifier classifier(options.model, predict);
  // Each classification is one predict() call of one pair, whose progress line would be noise.
  Progress::set_quiet(true);
  ExplanationResult result = explain_episode(ep, classifier, options.refine);
  OrderedJson doc = result_json(ep, result);
  doc["model"] = options.model;
  doc["max_length"] = options.max_length;
  doc["options"] = {{"key_frames_only", options.refine.key_frames_only},
                    {"single_part", options.refine.fallback_single},
                    {"search_after_failure", options.refine.search_after_failure},
                    {"attempts", options.refine.max_attempts},
                    {"min_margin", options.refine.min_margin}};
  std::string json = doc.dump(1) + "\n";
  std::string svg = explanation_svg(ep, result);
  std::string html = explanation_html(ep, result);
  write_output_dir(options.out, rule, [&](const std::filesystem::path& tmp) {
    write_file_atomic(tmp / "explanation.json", json);
    write_file_atomic(tmp / "explanation.svg", svg);
    write_file_atomic(tmp / "explanation.html", html);
  });
  ExplainSummary s;
  s.found = result.refined && result.refined->coherent;
  s.outcome = result.refined ? result.refined->outcome : "";
  s.verdict = to_string(result.refined ? result.refined->verdict : result.base_verdict);
  s.text = result.refined ? result.refined->text : result.base_text;
  // The text can run to thousands of words (a refined explanation lists the whole sub-graph);
  // the summary line shows its start, the files hold all of it.
  s.preview = s.text;
  constexpr size_t kPreview = 200;
  if (s.preview.size() > kPreview) {
    size_t cut = s.preview.rfind(' ', kPreview);
    if (cut == std::string::npos || cut < kPreview / 2) {
      cut = kPreview;
      while (cut > 0 && (static_cast<unsigned char>(s.preview[cut]) & 0xC0) == 0x80) --cut;
    }
    s.preview = s.preview.substr(0, cut) + " … (" + std::to_string(s.text.size()) +
                " bytes in all, in explanation.json)";
  }
  s.reason = result.reason;
  s.classifications = result.classifications;
  return s;
}

}  // namespace cohex::explain
