#include "explain/run_explain.h"

#include <filesystem>
#include <vector>

#include "core/error.h"
#include "core/file_util.h"
#include "core/output_dir.h"
#include "core/progress.h"
#include "eval/svg.h"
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

Written explain_one(const Episode& ep,
                    PairClassifier& classifier,
                    const ExplainOptions& options,
                    int index) {
  Written w;
  w.result = explain_episode(ep, classifier, options.refine);
  OrderedJson doc = result_json(ep, w.result);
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
  w.json = doc.dump(1) + "\n";
  const FigureInfo info{options.model, options.episode, index};
  w.svg = explanation_svg(ep, w.result, info);
  w.html = explanation_html(ep, w.result, info);
  return w;
}

void write_three(const std::filesystem::path& dir, const Written& w) {
  std::filesystem::create_directories(dir);
  write_file_atomic(dir / "explanation.json", w.json);
  write_file_atomic(dir / "explanation.svg", w.svg);
  write_file_atomic(dir / "explanation.html", w.html);
}

// The outcomes in the order the summary lists them (Refined::outcome).
const char* const kOutcomes[] = {"as_given", "after_search", "by_template", "uncertain",
                                 "fallback"};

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
  h += "<table>\n<tr><th>outcome</th><th>episodes</th></tr>\n";
  for (const char* k : kOutcomes) {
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
         std::to_string(r["step"].get<int>()) + "</td><td>" + e(r["expected"].get<std::string>()) +
         "</td><td>" + e(r["judged"].get<std::string>()) + "</td></tr>\n";
  }
  return h + "</table>\n</body>\n</html>\n";
}

// An episode's final answer against its ground truth, for the summary's rows.
std::string judged(const EpisodeScore& s) {
  if (!s.scored) return "-";
  if (s.critical_error) return "critical error";
  if (s.false_replacement) return "false replacement";
  return s.presented_coherent ? "right" : "not presented as coherent";
}

}  // namespace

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
  ModelClassifier model(options.model, predict);
  RulesFirstOptions rules_options;
  rules_options.free_text = options.rules_free_text;
  RulesFirstClassifier rules_first(model, rules_options);
  PairClassifier& classifier = options.rules_first ? static_cast<PairClassifier&>(rules_first)
                                                   : static_cast<PairClassifier&>(model);
  // Each classification is one predict() call of one pair, whose progress line would be noise.
  Progress::set_quiet(true);
  std::vector<Written> written;
  for (int k = 0; k < n; ++k) {
    written.push_back(explain_one(episodes[static_cast<size_t>(k)], classifier, options,
                                  options.all ? k : options.index));
  }
  ExplainSummary s;
  s.episodes = n;
  if (options.rules_first) {
    s.rule_labels = rules_first.rule_labels();
    s.model_labels = rules_first.model_labels();
  }
  OrderedJson summary;
  std::string score_page;
  if (options.all) {
    OrderedJson rows = OrderedJson::array();
    for (const char* k : kOutcomes) s.outcomes[k] = 0;
    int coherent = 0;
    for (int k = 0; k < n; ++k) {
      const ExplanationResult& r = written[static_cast<size_t>(k)].result;
      const Episode& ep = episodes[static_cast<size_t>(k)];
      ++s.outcomes[r.refined->outcome];
      coherent += r.refined->coherent ? 1 : 0;
      s.classifications += r.classifications;
      rows.push_back({{"index", k},
                      {"folder", "episode-" + std::to_string(k)},
                      {"task", ep.task},
                      {"family", ep.failure_type + (ep.variant.empty() ? "" : "_" + ep.variant)},
                      {"base", to_string(r.base_verdict) + std::string(r.base_certain ? "" : "?")},
                      {"outcome", r.refined->outcome},
                      {"how", r.refined->how},
                      {"step", r.refined->step},
                      {"expected", ep.expected ? to_string(ep.expected->text) : "-"},
                      {"judged", judged(score_episode(ep, r))}});
    }
    summary["episode_file"] = options.episode;
    summary["model"] = options.model;
    summary["episodes"] = n;
    summary["coherent"] = coherent;
    summary["outcomes"] = OrderedJson::object();
    for (const char* k : kOutcomes) summary["outcomes"][k] = s.outcomes[k];
    summary["classifications"] = s.classifications;
    summary["rules_first"] = options.rules_first;
    summary["free_text"] = options.rules_free_text;
    std::vector<const ExplanationResult*> results;
    for (const Written& w : written) results.push_back(&w.result);
    const ExplainScore score = score_explanations(episodes, results);
    summary["score"] = score_json(score);
    s.score = format_score(score);
    score_page = score_html(score);
    summary["rows"] = rows;
    s.found = coherent == n;
  }
  write_output_dir(options.out, rule, [&](const std::filesystem::path& tmp) {
    if (!options.all) {
      write_three(tmp, written.front());
      return;
    }
    for (int k = 0; k < n; ++k) {
      write_three(tmp / ("episode-" + std::to_string(k)), written[static_cast<size_t>(k)]);
    }
    write_file_atomic(tmp / "summary.json", summary.dump(1) + "\n");
    write_file_atomic(tmp / "summary.html", summary_html(options, summary, score_page));
  });
  if (options.all) return s;
  const ExplanationResult& result = written.front().result;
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
