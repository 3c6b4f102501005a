#include "explain/run_explain.h"

#include <cstdio>
#include <filesystem>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/file_util.h"
#include "core/output_dir.h"
#include "core/progress.h"
#include "eval/svg.h"
#include "explain/degenerate.h"
#include "explain/model_classifier.h"
#include "explain/render.h"
#include "explain/rules_classifier.h"
#include "explain/score.h"

namespace cohex::explain {

namespace {

// The three files of one explanation.
struct Written {
  ExplanationResult result;
  std::string json, svg, html;
};

// The files of one explained episode; `warning` (a degenerate model) goes on its pages and
// into explanation.json.
Written render_one(const Episode& ep,
                   ExplanationResult result,
                   const ExplainOptions& options,
                   int index,
                   const std::string& warning) {
  Written w;
  w.result = std::move(result);
  ExplanationFiles files = render_explanation(ep, w.result, options, index, warning);
  w.json = std::move(files.json);
  w.svg = std::move(files.svg);
  w.html = std::move(files.html);
  return w;
}

void write_three(const std::filesystem::path& dir, const Written& w) {
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "explanation.json", w.json);
  write_file_atomic(dir / "explanation.svg", w.svg);
  write_file_atomic(dir / "explanation.html", w.html);
}

// An episode's final answer against its ground truth, for the summary's rows.
std::string judged(const EpisodeScore& s) {
  if (!s.scored) return "-";
  if (s.critical_error) return "critical error";
  if (s.false_replacement) return "false replacement";
  return s.presented_coherent ? "right" : "not presented as coherent";
}

// summary.json of --all; fills the counts of `s` (outcomes, classifications, found) and its
// score against the episodes' ground truth.
OrderedJson summary_json(const ExplainOptions& options,
                         const std::vector<Episode>& episodes,
                         const std::vector<Written>& written,
                         ExplainSummary* s) {
  const int n = static_cast<int>(written.size());
  OrderedJson rows = OrderedJson::array();
  for (Outcome k : all_outcomes()) s->outcomes[to_string(k)] = 0;
  int coherent = 0;
  for (int k = 0; k < n; ++k) {
    const ExplanationResult& r = written[static_cast<size_t>(k)].result;
    const Episode& ep = episodes[static_cast<size_t>(k)];
    ++s->outcomes[to_string(r.refined->outcome)];
    coherent += r.refined->coherent ? 1 : 0;
    s->classifications += r.classifications;
    rows.push_back({{"index", k},
                    {"folder", "episode-" + std::to_string(k)},
                    {"task", ep.task},
                    {"family", ep.failure_type + (ep.variant.empty() ? "" : "_" + ep.variant)},
                    {"base", to_string(r.base_verdict) + std::string(r.base_certain ? "" : "?")},
                    {"outcome", to_string(r.refined->outcome)},
                    {"how", to_string(r.refined->how)},
                    {"step", r.refined->step},
                    {"expected", ep.expected ? to_string(ep.expected->text) : "-"},
                    {"judged", judged(score_episode(ep, r))}});
  }
  OrderedJson summary;
  summary["episode_file"] = options.episode;
  summary["model"] = options.model;
  summary["model_warning"] = s->warning.empty() ? OrderedJson(nullptr) : OrderedJson(s->warning);
  summary["min_margin"] = options.refine.min_margin;
  summary["episodes"] = n;
  summary["coherent"] = coherent;
  summary["outcomes"] = OrderedJson::object();
  for (Outcome k : all_outcomes()) summary["outcomes"][to_string(k)] = s->outcomes[to_string(k)];
  summary["classifications"] = s->classifications;
  summary["rules_first"] = options.rules_first;
  summary["free_text"] = options.rules_free_text;
  std::vector<const ExplanationResult*> results;
  for (const Written& w : written) results.push_back(&w.result);
  const ExplainScore score = score_explanations(episodes, results);
  summary["score"] = score_json(score);
  s->score = format_score(score);
  s->score_html = score_html(score);
  summary["rows"] = rows;
  s->found = coherent == n;
  return summary;
}

}  // namespace

ExplanationFiles render_explanation(const Episode& ep,
                                    const ExplanationResult& result,
                                    const ExplainOptions& options,
                                    int index,
                                    const std::string& warning) {
  OrderedJson doc = result_json(ep, result);
  doc["model"] = options.model;
  doc["episode_file"] = options.episode;
  doc["index"] = index;
  doc["max_length"] = options.max_length;
  doc["options"] = {{"key_frames_only", options.refine.key_frames_only},
                    {"single_part", options.refine.fallback_single},
                    {"search_after_failure", options.refine.search_after_failure},
                    {"attempts", options.refine.max_attempts},
                    {"min_margin", options.refine.min_margin},
                    {"rules_first", options.rules_first},
                    {"free_text", options.rules_free_text}};
  doc["model_warning"] = warning.empty() ? OrderedJson(nullptr) : OrderedJson(warning);
  ExplanationFiles files;
  files.json = doc.dump(1) + "\n";
  const FigureInfo info{options.model, options.episode, index, warning};
  files.svg = explanation_svg(ep, result, info);
  files.html = explanation_html(ep, result, info);
  return files;
}

std::string summary_html(const ExplainOptions& o,
                         const OrderedJson& summary,
                         const std::string& score_part) {
  auto e = [](const std::string& s) { return eval::xml_escape(s); };
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>cohex "
      "explain summary</title>\n<style>body{font-family:sans-serif;margin:16px}table{border-"
      "collapse:collapse;font-size:13px}td,th{border:1px solid #ddd;padding:3px 6px;text-align:"
      "left}th{background:#eceff1}td.n{text-align:right}</style>\n</head>\n<body>\n";
  h += "<h2>cohex explain: " + e(o.episode) + "</h2>\n<p>model " + e(o.model) + "</p>\n";
  if (summary.contains("model_warning") && summary["model_warning"].is_string()) {
    h += "<p style=\"color:#b71c1c;background:#ffebee;border:1px solid #e57373;padding:8px\">"
         "<b>Warning</b>: " +
         e(summary["model_warning"].get<std::string>()) + "</p>\n";
  }
  h += "<table>\n<tr><th>outcome</th><th>episodes</th></tr>\n";
  for (Outcome outcome : all_outcomes()) {
    const char* k = to_string(outcome);
    h += "<tr><td>" + std::string(k) + "</td><td class=\"n\">" +
         std::to_string(summary["outcomes"][k].get<int>()) + "</td></tr>\n";
  }
  h += "<tr><th>coherent</th><th>" + std::to_string(summary["coherent"].get<int>()) + " of " +
       std::to_string(summary["episodes"].get<int>()) + "</th></tr>\n</table>\n" + score_part;
  h += "<h3>Episodes</h3>\n<table>\n<tr><th>index</th><th>task</th><th>family</th><th>base</th>"
       "<th>outcome</th><th>how</th><th>step</th><th>truth</th><th>judged</th></tr>\n";
  for (const auto& r : summary["rows"]) {
    std::string dir = r["folder"].get<std::string>();
    h += "<tr><td><a href=\"" + e(dir) + "/explanation.html\">" +
         std::to_string(r["index"].get<int>()) + "</a></td><td>" + e(r["task"].get<std::string>()) +
         "</td><td>" + e(r["family"].get<std::string>()) + "</td><td>" +
         e(r["base"].get<std::string>()) + "</td><td>" + e(r["outcome"].get<std::string>()) +
         "</td><td>" + e(r["how"].get<std::string>()) + "</td><td class=\"n\">" +
         std::to_string(r["step"].get<int>()) + "</td><td>" + e(r.value("expected", "-")) +
         "</td><td>" + e(r.value("judged", "-")) + "</td></tr>\n";
  }
  char margin[32];
  std::snprintf(margin, sizeof margin, "%g", o.refine.min_margin);
  h += "</table>\n<p>base: the classifier's verdict on the given text at the failure step, E "
       "entailed (⊨), N neutral (⊭), C contradicted (⊥). E? = entailed but uncertain: the "
       "margin between the top two probabilities was below " +
       std::string(margin) +
       " (--min-margin), so the verdict was not taken as it stands (N? and C? likewise). step: "
       "the plan step whose graphic is presented, numbered as in each explanation's plan.</p>\n";
  return h + "</body>\n</html>\n";
}

ExplainSummary run_explain(const ExplainOptions& options) {
  if (options.max_length < 0) throw UserError("--max-length must be 0 (none) or positive");
  if (options.all && options.index != 0) throw UserError("--all and --index exclude each other");
  if (options.rules_free_text && !options.rules_first) {
    throw UserError("--free-text reads free text for --rules-first; give both");
  }
  OutputDirRule rule;
  rule.command = "explain";
  rule.force = options.force;
  rule.inputs = {options.episode, options.model};
  // Before the model is loaded, so that a refused folder costs nothing.
  check_output_dir(options.out, rule);
  // The episodes first: a bad file fails fast, before the model is loaded.
  std::vector<Episode> episodes;
  const int n = options.all ? count_episodes(options.episode) : 1;
  for (int k = 0; k < n; ++k) {
    episodes.push_back(read_episode(options.episode, options.all ? k : options.index));
  }
  model::PredictOptions predict;
  predict.batch_size = 1;
  predict.max_length = options.max_length;
  ModelClassifier model(options.model, predict, options.quantize);
  RulesFirstOptions rules_options;
  rules_options.free_text = options.rules_free_text;
  RulesFirstClassifier rules_first(model, rules_options);
  PairClassifier& classifier = options.rules_first ? static_cast<PairClassifier&>(rules_first)
                                                   : static_cast<PairClassifier&>(model);
  // Each classification is one predict() call of one pair, whose progress line would be noise.
  Progress::set_quiet(true);
  std::vector<ExplanationResult> results;
  std::vector<const ExplanationResult*> all_results;
  for (int k = 0; k < n; ++k) {
    results.push_back(
        explain_episode(episodes[static_cast<size_t>(k)], classifier, options.refine));
  }
  for (const auto& r : results) all_results.push_back(&r);
  // Judged on every pair the run classified: --all's episodes together give more evidence.
  ExplainSummary s;
  s.warning = degeneracy_warning(model_degeneracy(all_results));
  std::vector<Written> written;
  for (int k = 0; k < n; ++k) {
    written.push_back(render_one(episodes[static_cast<size_t>(k)],
                                 std::move(results[static_cast<size_t>(k)]), options,
                                 options.all ? k : options.index, s.warning));
  }
  s.episodes = n;
  if (options.rules_first) {
    s.rule_labels = rules_first.rule_labels();
    s.model_labels = rules_first.model_labels();
  }
  OrderedJson summary;
  if (options.all) summary = summary_json(options, episodes, written, &s);
  write_output_dir(options.out, rule, [&](const std::filesystem::path& tmp) {
    if (!options.all) {
      write_three(tmp, written.front());
      return;
    }
    for (int k = 0; k < n; ++k) {
      write_three(tmp / ("episode-" + std::to_string(k)), written[static_cast<size_t>(k)]);
    }
    write_file_atomic(tmp / "summary.json", summary.dump(1) + "\n");
    write_file_atomic(tmp / "summary.html", summary_html(options, summary, s.score_html));
  });
  if (options.all) return s;
  const ExplanationResult& result = written.front().result;
  s.found = result.refined && result.refined->coherent;
  s.outcome = result.refined ? to_string(result.refined->outcome) : "";
  s.verdict = to_string(result.refined ? result.refined->verdict : result.base_verdict);
  if (result.refined && !result.refined->coherent && result.refined->margin < result.min_margin) {
    char margin[64];
    std::snprintf(margin, sizeof margin, ", uncertain: margin %.3f < %g", result.refined->margin,
                  result.min_margin);
    s.verdict += margin;
  }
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
