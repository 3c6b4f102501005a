// `cohex report`: the page, the CSV files and writing them. See html_report.h.

#include "pipeline/html_report.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <set>

#include "core/error.h"
#include "core/file_util.h"
#include "core/output_dir.h"
#include "core/progress.h"
#include "core/run_info.h"
#include "data/unseen_tasks.h"
#include "eval/paper_numbers.h"
#include "eval/svg.h"
#include "pipeline/aggregate.h"
#include "pipeline/html_report_script.h"

namespace cohex::pipeline {
namespace fs = std::filesystem;

namespace {

using eval::xml_escape;

constexpr const char* kClassHeads[] = {"⊥ (C)", "⊨ (E)", "⊭ (N)"};

// Whether test pair `p` belongs to subset `name` (every per-pair subset of eval::evaluate; the
// triplet level has no per-pair membership).
bool in_subset(const ReportPair& p, const std::string& name) {
  if (name == "all") return true;
  if (name == "plan" || name == "observation") return p.pair.premise_type == name;
  if (name == "unseen") return p.unseen;
  if (name == eval::kNovelSubset) return !p.in_train;
  if (name == eval::kRoboFailSubset) return p.source == "robofail";
  if (name == eval::kCounterfactualSubset) return p.source == "counterfactual";
  if (name.rfind(eval::kFamilySubsetPrefix, 0) == 0) {
    return !p.family.empty() &&
           name.substr(std::string(eval::kFamilySubsetPrefix).size()) == p.family;
  }
  return false;
}

// The subsets a row of the error browser filters by, space-separated and space-padded.
std::string subsets_attr(const ReportPair& p, const std::vector<std::string>& names) {
  std::string out = " ";
  for (const std::string& n : names) {
    if (in_subset(p, n)) out += n + " ";
  }
  return out;
}

std::vector<const ReportSystem*> ran_systems(const ReportExperiment& e) {
  std::vector<const ReportSystem*> out;
  for (const ReportSystem& s : e.systems) {
    if (!s.skipped && !s.runs.empty()) out.push_back(&s);
  }
  return out;
}

// The systems evaluated on a test split: a training run's folder has none.
std::vector<const ReportSystem*> evaluated_systems(const ReportExperiment& e) {
  if (e.kind == ReportKind::kTraining) return {};
  return ran_systems(e);
}

std::vector<std::string> report_subsets(const ReportExperiment& e) {
  for (const ReportSystem* s : ran_systems(e)) return s->runs.front().eval.subset_names();
  return eval::kSubsetNames;
}

// One table cell's numbers: per-class and macro-F1 over seeds, the bootstrap CI of macro-F1.
struct CellStats {
  long long n = 0;                          // pairs (or triplets) in the subset
  size_t runs = 0;                          // seeds averaged
  std::array<MeanStd, kNumCoherence> f1{};  // C, E, N
  MeanStd macro;                            // macro-F1
  double ci_low = NAN, ci_high = NAN;       // 95% percentile bootstrap; NaN: none
};

CellStats cell_stats(const ReportExperiment& e, const ReportSystem& s, const std::string& subset) {
  CellStats c;
  std::array<std::vector<double>, kNumCoherence> f1;
  std::vector<double> macro;
  for (const ReportRun& r : s.runs) {
    if (!r.eval.has_subset(subset)) continue;
    const eval::Metrics& m = r.eval.subset(subset);
    c.n = m.n;
    for (int k = 0; k < kNumCoherence; ++k) f1[k].push_back(m.per_class[k].f1);
    macro.push_back(m.macro_f1);
  }
  c.runs = macro.size();
  for (int k = 0; k < kNumCoherence; ++k) c.f1[k] = mean_std(f1[k]);
  c.macro = mean_std(macro);
  if (subset == "triplet" || c.runs == 0) return c;
  // The same resampling as results.json's CI (aggregate.h), on the subset's pairs.
  std::vector<Coherence> gold;
  std::vector<std::vector<Coherence>> preds(s.runs.size());
  for (size_t i = 0; i < e.test.size(); ++i) {
    if (!in_subset(e.test[i], subset)) continue;
    gold.push_back(parse_coherence(e.test[i].pair.label).value_or(Coherence::kN));
    for (size_t r = 0; r < s.runs.size(); ++r) preds[r].push_back(s.runs[r].predicted[i]);
  }
  const auto ci = bootstrap_macro_f1(gold, preds, e.bootstrap_samples);
  c.ci_low = ci.first;
  c.ci_high = ci.second;
  return c;
}

// Every (system, subset) cell of an experiment, computed once for the page and the CSV.
using StatsTable = std::map<std::pair<const ReportSystem*, std::string>, CellStats>;

StatsTable stats_table(const ReportExperiment& e) {
  StatsTable t;
  for (const ReportSystem* s : evaluated_systems(e)) {
    for (const std::string& n : report_subsets(e)) t[{s, n}] = cell_stats(e, *s, n);
  }
  return t;
}

std::string mean_sd(const MeanStd& m, size_t runs) {
  return runs > 1 ? fmt::format("{:.2f} ± {:.2f}", m.mean, m.std) : fmt::format("{:.2f}", m.mean);
}

std::string ci_text(const CellStats& c) {
  return std::isnan(c.ci_low) ? "–" : fmt::format("[{:.2f}, {:.2f}]", c.ci_low, c.ci_high);
}

std::string seeds_text(const ReportSystem& s) {
  if (s.mode == SystemMode::kRules || s.mode == SystemMode::kBaseline) return mode_name(s.mode);
  return s.runs.size() == 1 ? "1 run" : fmt::format("{} seeds", s.runs.size());
}

// An SVG document inlined in the page: no prolog, and no xmlns (the HTML parser puts <svg> in
// the SVG namespace itself), so the page holds no URL at all.
std::string inline_svg(const std::string& svg) {
  std::string s = svg.substr(svg.find("<svg"));
  const std::string ns = " xmlns=\"http://www.w3.org/2000/svg\"";
  if (const size_t at = s.find(ns); at != std::string::npos) s.erase(at, ns.size());
  return s;
}

std::string table_head(bool with_source) {
  std::string h = "<thead><tr><th>System</th>";
  if (with_source) h += "<th>Source</th>";
  for (const char* c : kClassHeads) h += fmt::format("<th>{}</th>", c);
  return h + "<th>Macro-F1</th><th>95% CI</th><th>n</th></tr></thead>\n";
}

std::string stats_row(const ReportSystem& s, const CellStats& c, bool with_source) {
  std::string row = fmt::format("<tr><td>{}</td>", xml_escape(s.name));
  if (with_source) row += fmt::format("<td>cohex ({})</td>", seeds_text(s));
  // A run that did not report the subset (the quickstart's baseline has no `novel`): no numbers.
  if (c.runs == 0)
    return row + "<td>–</td><td>–</td><td>–</td><td>–</td><td>–</td><td></td></tr>\n";
  for (int k = 0; k < kNumCoherence; ++k)
    row += fmt::format("<td>{}</td>", mean_sd(c.f1[k], c.runs));
  return row + fmt::format("<td><b>{}</b></td><td>{}</td><td>{}</td></tr>\n",
                           mean_sd(c.macro, c.runs), ci_text(c), c.n);
}

bool paper_unseen(const std::vector<std::string>& types) {
  return std::set<std::string>(types.begin(), types.end()) ==
         std::set<std::string>{"make salad", "warm water", "store egg"};
}

// The pairs (or triplets) of `subset` in the test set: the most any system's run reported (a
// run that did not evaluate the subset reports none).
long long subset_size(const StatsTable& stats,
                      const std::vector<const ReportSystem*>& systems,
                      const std::string& subset) {
  long long n = 0;
  for (const ReportSystem* s : systems) n = std::max(n, stats.at({s, subset}).n);
  return n;
}

// The one line that says why the paper's rows are absent, or "" beside the paper's own split.
std::string paper_rows_note(const ReportExperiment& e) {
  if (e.paper_split) return "";
  const std::string test_set = e.test_set.empty() ? e.test_source : e.test_set;
  return "<p class=\"note\">" +
         eval::paper_rows_absent_line(xml_escape(test_set), static_cast<long long>(e.test.size())) +
         "</p>\n";
}

// Tables I–IV and the triplet level, then the novel / source tables and the families table. A
// subset without pairs is one sentence instead of its table.
std::string tables_html(const ReportExperiment& e, const StatsTable& stats, const std::string& id) {
  const std::vector<const ReportSystem*> systems = ran_systems(e);
  std::string h = systems.empty() ? "" : paper_rows_note(e);
  auto empty = [&](const std::string& name) {
    if (systems.empty() || subset_size(stats, systems, name) > 0) return false;
    h += "<p class=\"note empty\">" + xml_escape(eval::empty_subset_sentence(name)) + "</p>\n";
    return true;
  };
  for (const std::string& name : eval::kSubsetNames) {
    if (empty(name)) continue;
    const eval::PaperTable* paper = eval::paper_table_for(name);
    const bool unseen = name == "unseen";
    const bool paper_rows =
        e.paper_split && paper != nullptr && (!unseen || paper_unseen(e.unseen_task_types));
    std::string caption =
        paper == nullptr
            ? "Triplet level (plan and observation pairs composed; not in the paper)"
            : paper->table + " — " +
                  (unseen ? data::unseen_caption(e.unseen_task_types) : paper->description);
    h += fmt::format(
        "<table class=\"results\" id=\"{}-{}\" data-subset=\"{}\">\n<caption>{}</caption>\n", id,
        file_slug(name), name, xml_escape(caption));
    h += table_head(true) + "<tbody>\n";
    for (const ReportSystem* s : systems) h += stats_row(*s, stats.at({s, name}), true);
    if (paper_rows) {
      for (const eval::PaperRow& r : paper->rows) {
        h += fmt::format(
            "<tr class=\"paper\"><td>{}</td><td>paper</td><td>{:.2f}</td><td>{:.2f}</td>"
            "<td>{:.2f}</td><td><b>{:.2f}</b></td><td>–</td><td></td></tr>\n",
            xml_escape(r.system), r.f1[0], r.f1[1], r.f1[2], r.macro_f1);
      }
    }
    h += "</tbody></table>\n";
    if (unseen) {
      const bool other_types = e.paper_split && !paper_rows;
      h += fmt::format("<p class=\"note\">Held-out task types from {}.{}</p>\n",
                       xml_escape(e.unseen_from),
                       other_types ? " The paper's rows are not shown: its Table IV holds out "
                                     "make salad, warm water and store egg."
                                   : "");
    }
  }
  std::vector<std::string> families;
  for (const std::string& name : report_subsets(e)) {
    if (std::find(eval::kSubsetNames.begin(), eval::kSubsetNames.end(), name) !=
        eval::kSubsetNames.end()) {
      continue;
    }
    if (name.rfind(eval::kFamilySubsetPrefix, 0) == 0) {
      families.push_back(name);
      continue;
    }
    if (empty(name)) continue;
    const std::string caption =
        name == eval::kNovelSubset
            ? "novel — test pairs that no system trained on (not in the training data)"
            : "Subset " + name;
    h += fmt::format(
        "<table class=\"results\" id=\"{}-{}\" data-subset=\"{}\">\n<caption>{}</caption>\n", id,
        file_slug(name), xml_escape(name), xml_escape(caption));
    h += table_head(false) + "<tbody>\n";
    for (const ReportSystem* s : systems) h += stats_row(*s, stats.at({s, name}), false);
    h += "</tbody></table>\n";
  }
  if (!families.empty() && !systems.empty()) {
    h += fmt::format(
        "<table class=\"results\" id=\"{}-families\">\n<caption>Counterfactual test pairs by "
        "failure family (macro-F1, mean ± sd over seeds)</caption>\n<thead><tr><th>Family</th>"
        "<th>n</th>",
        id);
    for (const ReportSystem* s : systems) h += "<th>" + xml_escape(s->name) + "</th>";
    h += "</tr></thead><tbody>\n";
    for (const std::string& f : families) {
      const CellStats& first = stats.at({systems.front(), f});
      h +=
          fmt::format("<tr><td>{}</td><td>{}</td>",
                      xml_escape(f.substr(std::string(eval::kFamilySubsetPrefix).size())), first.n);
      for (const ReportSystem* s : systems) {
        const CellStats& c = stats.at({s, f});
        h += "<td>" + mean_sd(c.macro, c.runs) + "</td>";
      }
      h += "</tr>\n";
    }
    h += "</tbody></table>\n";
  }
  return h;
}

std::string seconds_text(double s) {
  if (s < 0) return "–";
  const long long t = std::llround(s);
  return t >= 60 ? fmt::format("{}m{:02d}s", t / 60, t % 60) : fmt::format("{}s", t);
}

// Provenance: one row per run, its configuration folded under it.
std::string runs_html(const ReportExperiment& e, const std::string& id) {
  std::string h = fmt::format(
      "<table class=\"runs\" id=\"{}-runs\">\n<caption>Runs: seeds, folders, timings (training "
      "time: run_info.json's started_at to metrics.json)</caption>\n<thead><tr><th>System</th>"
      "<th>Mode</th><th>Seed</th><th>Started</th><th>Training time</th><th>Examples/s</th>"
      "<th>Steps</th><th>Best val macro-F1</th><th>Folder</th></tr></thead><tbody>\n",
      id);
  std::string configs;
  for (const ReportSystem* s : ran_systems(e)) {
    for (const ReportRun& r : s->runs) {
      double best = -1;
      for (const CurvePoint& p : r.val_f1) best = std::max(best, p.value);
      h += fmt::format(
          "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
          "<td>{}</td><td class=\"path\">{}</td></tr>\n",
          xml_escape(s->name), mode_name(s->mode), r.seed, xml_escape(r.started_at),
          seconds_text(r.train_seconds),
          r.examples_per_s < 0 ? "–" : fmt::format("{:.0f}", r.examples_per_s),
          r.loss.empty() ? "–" : fmt::format("{:.0f}", r.loss.back().step),
          best < 0 ? "–" : fmt::format("{:.3f}", best), xml_escape(r.dir));
      std::string body;
      if (!r.train_config.is_null()) body += "training: " + r.train_config.dump(2) + "\n";
      if (!r.eval_config.is_null()) body += "evaluation: " + r.eval_config.dump(2) + "\n";
      if (!body.empty()) {
        configs += fmt::format(
            "<details><summary>{} seed {}: resolved configuration</summary>"
            "<pre>{}</pre></details>\n",
            xml_escape(s->name), r.seed, xml_escape(body));
      }
    }
  }
  return h + "</tbody></table>\n" + configs;
}

std::string charts_html(const std::vector<ReportChart>& charts, const std::string& section) {
  std::string h;
  for (const ReportChart& c : charts) {
    if (c.section != section) continue;
    h += fmt::format("<figure class=\"chart\">{}<figcaption>{}</figcaption></figure>\n",
                     inline_svg(c.svg), xml_escape(c.caption));
  }
  return h.empty() ? "<p class=\"note\">Nothing to show.</p>\n" : h;
}

// A single training run: one chart per scalar of its log, grouped as TensorBoard's scalars page
// groups tags, a smoothing slider (shown once the script runs), the run's row and configuration.
std::string training_html(const ReportExperiment& e, size_t index) {
  const std::string id = fmt::format("exp{}", index + 1);
  const std::vector<ReportChart> charts = report_charts(e, index);
  std::string h =
      fmt::format("<section class=\"experiment training\" id=\"{}\">\n<h2>{}</h2>\n<p>{}</p>\n", id,
                  xml_escape(e.name), xml_escape(e.description));
  h += fmt::format("<p class=\"meta\">Folder <code>{}</code> · cohex {} (git {})</p>\n",
                   xml_escape(e.dir), xml_escape(e.cohex_version), xml_escape(e.git_commit));
  h += fmt::format(
      "<p class=\"note\">Each chart is one scalar of the log per optimiser step, drawn as "
      "TensorBoard's scalars page draws it: the bold line is the exponential moving average "
      "(smoothing {:.2f}, debiased), the faint line behind it the raw values.</p>\n"
      "<p class=\"smoothing\" hidden=\"hidden\"><label>Smoothing <input type=\"range\" "
      "class=\"smoothing\" min=\"0\" max=\"0.99\" step=\"0.01\" value=\"{:.2f}\"/></label> "
      "<output class=\"smoothing\">{:.2f}</output></p>\n",
      kDefaultSmoothing, kDefaultSmoothing, kDefaultSmoothing);
  for (const auto& [section, heading] :
       {std::pair<const char*, const char*>{"training", "Training"},
        {"validation", "Validation"},
        {"throughput", "Throughput"}}) {
    h += fmt::format("<h3 id=\"{}-{}\">{}</h3>\n<div class=\"scalars\">\n{}</div>\n", id, section,
                     heading, charts_html(charts, section));
  }
  return h + "<h3>Run</h3>\n" + runs_html(e, id) + "</section>\n";
}

std::string experiment_html(const ReportExperiment& e, size_t index) {
  if (e.kind == ReportKind::kTraining) return training_html(e, index);
  const std::string id = fmt::format("exp{}", index + 1);
  const StatsTable stats = stats_table(e);
  const std::vector<ReportChart> charts = report_charts(e, index);
  std::string h = fmt::format("<section class=\"experiment\" id=\"{}\">\n<h2>{}</h2>\n", id,
                              xml_escape(e.name));
  if (!e.description.empty()) h += "<p>" + xml_escape(e.description) + "</p>\n";
  h += fmt::format(
      "<p class=\"meta\">Folder <code>{}</code> · test split <code>{}</code> ({} pairs) · cohex {} "
      "(git {}) · CIs: 95% percentile bootstrap, {} resamples, averaged over seeds</p>\n",
      xml_escape(e.dir), xml_escape(e.test_source), e.test.size(), xml_escape(e.cohex_version),
      xml_escape(e.git_commit), e.bootstrap_samples);
  // The per-class bars first: the experiment at a glance, then its numbers.
  h += "<h3 id=\"" + id + "-classes\">F1 per class</h3>\n" + charts_html(charts, "classes");
  h += "<h3>Tables</h3>\n" + tables_html(e, stats, id);
  std::string skipped, notes;
  for (const ReportSystem& s : e.systems) {
    if (s.skipped) {
      skipped +=
          fmt::format("<li><b>{}</b>: {}</li>\n", xml_escape(s.name), xml_escape(s.skip_reason));
    }
    for (const std::string& n : s.notes) notes += "<li>" + xml_escape(n) + "</li>\n";
  }
  if (!skipped.empty())
    h += "<h3>Skipped systems</h3>\n<ul class=\"skipped\">\n" + skipped + "</ul>\n";
  if (!notes.empty()) h += "<h3>Notes</h3>\n<ul>\n" + notes + "</ul>\n";
  h += "<h3 id=\"" + id + "-curves\">Learning curves</h3>\n" + charts_html(charts, "curves");
  h += "<h3 id=\"" + id + "-families\">F1 per failure family</h3>\n" +
       charts_html(charts, "families");
  h += "<h3 id=\"" + id + "-confusion\">Confusion matrices</h3>\n<div class=\"grid\">" +
       charts_html(charts, "confusion") + "</div>\n";
  h += "<h3>Runs</h3>\n" + runs_html(e, id);
  h += fmt::format(
      "<details><summary>Resolved experiment configuration</summary><pre>{}</pre>"
      "</details>\n</section>\n",
      xml_escape(e.config.dump(2)));
  return h;
}

std::string options_html(const std::set<std::string>& values, const std::string& any) {
  std::string h = "<option value=\"\">" + any + "</option>";
  for (const std::string& v : values) {
    h += fmt::format("<option value=\"{0}\">{0}</option>", xml_escape(v));
  }
  return h;
}

// A JSON string for the page's data block. The block is the text of a <script> element that an
// XML checker also reads, so '<' (which could end it early as "</script>"), '>' and '&' are
// written as \u escapes: JSON.parse gives the same string back.
std::string json_text(const std::string& s) {
  const std::string dumped = Json(s).dump(-1, ' ', false, Json::error_handler_t::replace);
  std::string out;
  out.reserve(dumped.size());
  for (char c : dumped) {
    if (c == '<') {
      out += "\\u003c";
    } else if (c == '>') {
      out += "\\u003e";
    } else if (c == '&') {
      out += "\\u0026";
    } else {
      out += c;
    }
  }
  return out;
}

// The error browser's rows as data for the script: per experiment its test pairs once and per
// run its predictions, so the block is a fraction of the rows' HTML (10 920 rows: about a tenth).
// Numbers are written as the rows show them (probabilities to 2 places, confidence to 4), so the
// script's rows read exactly like the scripts-off table's.
//   {"exps": [{"pairs": [[task_type, premise_type, family, source, in_train, gold, subsets,
//                         premise, hypothesis], ...],
//              "runs": [{"system", "seed", "pred": "CEN...", "probs": [[C, E, N] | null, ...],
//                        "conf": [number | null, ...]}, ...]}, ...]}
std::string browser_data(const std::vector<ReportExperiment>& experiments) {
  std::string j = "{\"exps\":[";
  for (size_t i = 0; i < experiments.size(); ++i) {
    const ReportExperiment& e = experiments[i];
    const std::vector<std::string> names = report_subsets(e);
    j += i ? ",\n{\"pairs\":[" : "\n{\"pairs\":[";
    for (size_t k = 0; k < e.test.size(); ++k) {
      const ReportPair& p = e.test[k];
      j += fmt::format("{}\n[{},{},{},{},{},{},{},{},{}]", k ? "," : "",
                       json_text(p.pair.task_type), json_text(p.pair.premise_type),
                       json_text(p.family), json_text(p.source), p.in_train ? 1 : 0,
                       json_text(p.pair.label), json_text(subsets_attr(p, names)),
                       json_text(p.pair.premise), json_text(p.pair.hypothesis));
    }
    j += "],\n\"runs\":[";
    bool first_run = true;
    for (const ReportSystem* s : evaluated_systems(e)) {
      for (const ReportRun& r : s->runs) {
        std::string pred, probs, conf;
        for (size_t k = 0; k < e.test.size(); ++k) {
          pred += to_string(r.predicted[k]);
          const char* sep = k ? "," : "";
          if (const auto& p = r.probs[k]) {
            probs += fmt::format("{}[{:.2f},{:.2f},{:.2f}]", sep, (*p)[0], (*p)[1], (*p)[2]);
            conf += fmt::format("{}{:.4f}", sep, (*p)[static_cast<int>(r.predicted[k])]);
          } else {
            probs += std::string(sep) + "null";
            conf += std::string(sep) + "null";
          }
        }
        j += fmt::format(
            "{}\n{{\"system\":{},\"seed\":{},\"pred\":\"{}\",\"probs\":[{}],"
            "\"conf\":[{}]}}",
            first_run ? "" : ",", json_text(s->name), r.seed, pred, probs, conf);
        first_run = false;
      }
    }
    j += "]}";
  }
  return j + "]}\n";
}

// The error browser. With scripts on, the browser builds a DOM only for the page of rows the
// script draws from the data block; the scripts-off tables lie inside <noscript>, which Chromium
// then keeps as unparsed text. A 10-system, 3-seed page (10 920 rows) built its whole table's
// DOM before and took 15 s or more to open on the 2-core machine (pipeline/html_report_bench.sh).
// With scripts off the <noscript> tables are the browser and the (useless) form stays hidden.
std::string browser_html(const std::vector<ReportExperiment>& experiments, long long page_size) {
  std::set<std::string> exps, systems, subsets, families;
  size_t total = 0;
  for (size_t i = 0; i < experiments.size(); ++i) {
    exps.insert(std::to_string(i + 1));
    for (const std::string& n : report_subsets(experiments[i])) {
      if (n != "triplet") subsets.insert(n);
    }
    for (const ReportSystem* s : evaluated_systems(experiments[i])) {
      systems.insert(s->name);
      total += s->runs.size() * experiments[i].test.size();
    }
    for (const ReportPair& p : experiments[i].test) {
      if (!p.family.empty()) families.insert(p.family);
    }
  }
  const std::set<std::string> labels = {"C", "E", "N"};
  std::string h = fmt::format(
      "<section id=\"errors\">\n<h2>Error browser</h2>\n<p class=\"note\">Every test pair of every "
      "run ({} rows). With scripts on, the filters below narrow them and the rows are paged {} at "
      "a "
      "time; the filters can also be set in the address, e.g. <code>report.html#system=BERT"
      "&amp;gold=C&amp;errors=1&amp;sort=conf-desc</code>. \"In train\": the pair also occurs in "
      "the training data the evaluation compared against (the complement of <code>novel</code>)."
      "</p>\n<div id=\"browser\" hidden=\"hidden\">\n<form id=\"filters\" class=\"filters\">\n",
      total, page_size);
  auto select = [&](const char* name, const char* label, const std::string& options) {
    h += fmt::format("<label>{} <select name=\"{}\">{}</select></label>\n", label, name, options);
  };
  if (experiments.size() > 1) select("exp", "Experiment", options_html(exps, "any"));
  select("system", "System", options_html(systems, "any"));
  select("subset", "Subset", options_html(subsets, "any"));
  select("gold", "Gold", options_html(labels, "any"));
  select("pred", "Predicted", options_html(labels, "any"));
  select("family", "Family", options_html(families, "any"));
  select("errors", "Rows",
         "<option value=\"\">all</option><option value=\"1\">misclassified only</option>");
  select("sort", "Order",
         "<option value=\"\">file order</option><option value=\"conf-desc\">confidence, high "
         "first</option><option value=\"conf-asc\">confidence, low first</option>");
  h += "</form>\n<p id=\"shown\" data-matching=\"" + std::to_string(total) + "\">" +
       std::to_string(total) +
       " rows</p>\n<p id=\"pager\"><button type=\"button\" id=\"prev\">previous page</button> "
       "<span id=\"page\"></span> <button type=\"button\" id=\"next\">next page</button></p>\n";
  const std::string head = fmt::format(
      "<thead><tr>{}<th>System</th><th>Seed</th><th>#</th><th>Task type</th><th>Premise</th>"
      "<th>Family</th><th>Source</th><th>In train</th><th>Gold</th><th>Predicted</th>"
      "<th>Probabilities</th><th>Confidence</th><th>Premise text</th><th>Hypothesis</th></tr>"
      "</thead>\n",
      experiments.size() > 1 ? "<th>Exp.</th>" : "");
  h += fmt::format(
      "<table id=\"pairs\" class=\"pairs\" data-page-size=\"{}\">\n{}<tbody></tbody></table>\n"
      "</div>\n<noscript>\n",
      page_size, head);
  // Scripts off: one row per test pair and one column per run (its prediction and confidence),
  // so each pair's text is written once rather than once per run: a tenth of the bytes of one
  // row per run, and the bytes are what a large page's load time follows even as <noscript>
  // text (pipeline/html_report_bench.sh).
  for (size_t i = 0; i < experiments.size(); ++i) {
    const ReportExperiment& e = experiments[i];
    if (e.kind == ReportKind::kTraining) continue;
    const std::vector<const ReportSystem*> ran = evaluated_systems(e);
    h += fmt::format(
        "<table id=\"pairs-all-{}\" class=\"pairs\">\n<caption>{}: every test pair, the "
        "prediction and confidence of each run</caption>\n<thead><tr><th>#</th><th>Task type</th>"
        "<th>Premise</th><th>Family</th><th>Source</th><th>In train</th><th>Gold</th>",
        i + 1, xml_escape(e.name));
    for (const ReportSystem* s : ran) {
      for (const ReportRun& r : s->runs) {
        h += fmt::format("<th>{} seed {}</th>", xml_escape(s->name), r.seed);
      }
    }
    h += "<th>Premise text</th><th>Hypothesis</th></tr></thead>\n<tbody>\n";
    for (size_t k = 0; k < e.test.size(); ++k) {
      const ReportPair& p = e.test[k];
      h += fmt::format(
          "<tr class=\"pair\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
          "<td>{}</td>",
          k + 1, xml_escape(p.pair.task_type), xml_escape(p.pair.premise_type),
          xml_escape(p.family), p.source, p.in_train ? "yes" : "no", p.pair.label);
      for (const ReportSystem* s : ran) {
        for (const ReportRun& r : s->runs) {
          const std::string pred = to_string(r.predicted[k]);
          const auto& probs = r.probs[k];
          h += fmt::format(
              "<td class=\"pred {}\">{}{}</td>", pred == p.pair.label ? "ok" : "wrong", pred,
              probs ? fmt::format(" {:.4f}", (*probs)[static_cast<int>(r.predicted[k])]) : "");
        }
      }
      h += fmt::format("<td class=\"text\">{}</td><td class=\"text\">{}</td></tr>\n",
                       xml_escape(p.pair.premise), xml_escape(p.pair.hypothesis));
    }
    h += "</tbody></table>\n";
  }
  h += "</noscript>\n";
  h += "<script type=\"application/json\" id=\"pairs-data\">" + browser_data(experiments) +
       "</script>\n";
  return h + "</section>\n";
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csv_line(const std::vector<std::string>& fields) {
  std::string line;
  for (size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + csv_field(fields[i]);
  return line + "\n";
}

std::string num(double v) { return std::isnan(v) ? "" : fmt::format("{:.6g}", v); }

}  // namespace

std::string html_report(const std::vector<ReportExperiment>& experiments, long long page_size) {
  // The error browser is over test pairs, the smoothing slider over training runs' scalars.
  bool evaluated = false, training = false;
  for (const ReportExperiment& e : experiments) {
    (e.kind == ReportKind::kTraining ? training : evaluated) = true;
  }
  std::string h =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n<title>cohex "
      "report</title>\n<style>\n" +
      std::string(kReportCss) + "</style>\n</head>\n<body>\n<h1>cohex " +
      (evaluated ? "experiment" : "training") + " report</h1>\n";
  h += fmt::format("<p class=\"meta\">Written by cohex {} (git {}) from {} folder(s). {}.</p>\n",
                   version(), git_commit(), experiments.size(), xml_escape(eval::kPaperCitation));
  h += "<nav><ul>\n";
  for (size_t i = 0; i < experiments.size(); ++i) {
    h +=
        fmt::format("<li><a href=\"#exp{}\">{}</a></li>\n", i + 1, xml_escape(experiments[i].name));
  }
  if (evaluated) h += "<li><a href=\"#errors\">Error browser</a></li>\n";
  h += "</ul></nav>\n";
  for (size_t i = 0; i < experiments.size(); ++i) h += experiment_html(experiments[i], i);
  if (evaluated) {
    h += browser_html(experiments, page_size);
    h += "<script>\n" + report_script() + "</script>\n";
  }
  if (training) h += "<script>\n" + std::string(kSmoothingScript) + "</script>\n";
  return h + "</body>\n</html>\n";
}

std::vector<ReportCsv> report_csvs(const std::vector<ReportExperiment>& experiments) {
  std::string tables = csv_line(
      {"experiment", "system", "mode", "seed", "subset", "n", "f1_C", "f1_E", "f1_N", "macro_f1"});
  std::string summary =
      csv_line({"experiment", "system", "subset", "n", "runs", "f1_C_mean", "f1_C_sd", "f1_E_mean",
                "f1_E_sd", "f1_N_mean", "f1_N_sd", "macro_f1_mean", "macro_f1_sd",
                "macro_f1_ci95_low", "macro_f1_ci95_high"});
  std::string curves = csv_line({"experiment", "system", "seed", "series", "step", "value"});
  std::string pairs = csv_line({"experiment", "system", "seed", "index", "task_id", "task_type",
                                "premise_type", "family", "source", "in_train", "gold", "predicted",
                                "p_C", "p_E", "p_N", "premise", "hypothesis"});
  for (const ReportExperiment& e : experiments) {
    const StatsTable stats = stats_table(e);
    if (e.kind == ReportKind::kTraining) {
      for (const ReportSystem& s : e.systems) {
        for (const ReportRun& r : s.runs) {
          for (const ScalarSeries& series : r.scalars) {
            for (const CurvePoint& p : series.points) {
              curves += csv_line(
                  {e.name, s.name, std::to_string(r.seed), series.name, num(p.step), num(p.value)});
            }
          }
        }
      }
    }
    for (const ReportSystem* s : evaluated_systems(e)) {
      for (const std::string& n : report_subsets(e)) {
        for (const ReportRun& r : s->runs) {
          if (!r.eval.has_subset(n)) continue;
          const eval::Metrics& m = r.eval.subset(n);
          tables += csv_line({e.name, s->name, mode_name(s->mode), std::to_string(r.seed), n,
                              std::to_string(m.n), num(m.per_class[0].f1), num(m.per_class[1].f1),
                              num(m.per_class[2].f1), num(m.macro_f1)});
        }
        const CellStats& c = stats.at({s, n});
        summary += csv_line({e.name, s->name, n, std::to_string(c.n), std::to_string(c.runs),
                             num(c.f1[0].mean), num(c.f1[0].std), num(c.f1[1].mean),
                             num(c.f1[1].std), num(c.f1[2].mean), num(c.f1[2].std),
                             num(c.macro.mean), num(c.macro.std), num(c.ci_low), num(c.ci_high)});
      }
      for (const ReportRun& r : s->runs) {
        const std::string seed = std::to_string(r.seed);
        for (const auto& [series, points] :
             {std::pair<const char*, const std::vector<CurvePoint>*>{"loss", &r.loss},
              {"val_macro_f1", &r.val_f1},
              {"lr", &r.lr}}) {
          for (const CurvePoint& p : *points) {
            curves += csv_line({e.name, s->name, seed, series, num(p.step), num(p.value)});
          }
        }
        for (size_t k = 0; k < e.test.size(); ++k) {
          const ReportPair& p = e.test[k];
          const auto& pr = r.probs[k];
          pairs += csv_line({e.name, s->name, seed, std::to_string(k + 1), p.pair.task_id,
                             p.pair.task_type, p.pair.premise_type, p.family, p.source,
                             p.in_train ? "1" : "0", p.pair.label, to_string(r.predicted[k]),
                             pr ? num((*pr)[0]) : "", pr ? num((*pr)[1]) : "",
                             pr ? num((*pr)[2]) : "", p.pair.premise, p.pair.hypothesis});
        }
      }
    }
  }
  return {{"tables.csv", tables},
          {"summary.csv", summary},
          {"curves.csv", curves},
          {"pairs.csv", pairs}};
}

size_t write_html_report(const HtmlReportOptions& options) {
  if (options.dirs.empty()) throw UserError("report: give at least one experiment folder");
  if (options.out.empty()) throw UserError("report: --out is required");
  if (options.page_size < 1) throw UserError("report: --page-size must be at least 1");
  std::vector<ReportExperiment> experiments;
  for (const std::string& d : options.dirs) {
    for (ReportExperiment& e : load_report_folder(d)) experiments.push_back(std::move(e));
  }
  // The extra folders follow the output-folder rule; checked before the page is written so that
  // a refusal leaves nothing half done.
  OutputDirRule rule;
  rule.command = "report";
  rule.force = options.force;
  rule.inputs = options.dirs;
  for (const std::string* d : {&options.svg_dir, &options.csv_dir}) {
    if (!d->empty()) check_output_dir(*d, rule);
  }
  write_file_atomic(options.out, html_report(experiments, options.page_size));
  status("report: {} experiment(s) in {}\n", experiments.size(), options.out);
  const Json config = {{"dirs", options.dirs}, {"out", options.out}};
  if (!options.svg_dir.empty()) {
    rule.flag = "--svg-dir";
    write_output_dir(options.svg_dir, rule, [&](const fs::path& tmp) {
      for (size_t i = 0; i < experiments.size(); ++i) {
        for (const ReportChart& c : report_charts(experiments[i], i)) {
          write_file_atomic(tmp / c.file, c.svg);
        }
      }
      write_run_info(tmp.string(), options.command, config, 0);
    });
    status("report: charts in {}\n", options.svg_dir);
  }
  if (!options.csv_dir.empty()) {
    rule.flag = "--csv";
    write_output_dir(options.csv_dir, rule, [&](const fs::path& tmp) {
      for (const ReportCsv& c : report_csvs(experiments))
        write_file_atomic(tmp / c.file, c.content);
      write_run_info(tmp.string(), options.command, config, 0);
    });
    status("report: CSV files in {}\n", options.csv_dir);
  }
  return experiments.size();
}

void write_report_beside(const fs::path& dir, const std::string& command) {
  // A page that cannot be made from the folder costs the run only this warning; a page that
  // cannot be written (disk full, I/O error) fails the command like any other of its outputs
  // (an output the command says it wrote must be on disk, whole).
  std::string page;
  try {
    page = html_report(load_report_folder(dir.string()), HtmlReportOptions().page_size);
  } catch (const UserError& e) {
    std::fprintf(stderr, "cohex %s: warning: report.html not written: %s\n", command.c_str(),
                 e.what());
    return;
  }
  write_file_atomic(dir / "report.html", page);
}

}  // namespace cohex::pipeline
