#include "eval/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <stdexcept>

#include "core/error.h"
#include "core/run_info.h"
#include "data/pairs.h"
#include "data/stats.h"
#include "data/unseen_tasks.h"
#include "eval/paper_numbers.h"

namespace cohex::eval {

const std::vector<std::string> kSubsetNames = {"all", "plan", "observation", "unseen", "triplet"};
const char* const kNovelSubset = "novel";
const char* const kRoboFailSubset = "source:robofail";
const char* const kCounterfactualSubset = "source:counterfactual";
const char* const kFamilySubsetPrefix = "family:";

PairKeys pair_keys(const std::vector<PairRecord>& pairs) {
  PairKeys keys;
  for (const PairRecord& p : pairs) keys.emplace(p.premise, p.hypothesis);
  return keys;
}

bool is_counterfactual_pair(const PairRecord& pair) {
  return pair.task_id.find("autogen") != std::string::npos;
}

namespace {

// Report order of the subsets after kSubsetNames: novel, the two sources, then the families by
// name with the entailing variant first ("dropped_e" before "dropped_c"), as the authors'
// tables list them.
int extra_rank(const std::string& name) {
  if (name == kNovelSubset) return 0;
  if (name == kRoboFailSubset) return 1;
  if (name == kCounterfactualSubset) return 2;
  return 3;
}

bool extra_before(const std::string& a, const std::string& b) {
  int ra = extra_rank(a), rb = extra_rank(b);
  if (ra != rb || ra < 3) return ra < rb;
  auto key = [](const std::string& n) {
    bool e = n.size() > 2 && n.compare(n.size() - 2, 2, "_e") == 0;
    bool c = n.size() > 2 && n.compare(n.size() - 2, 2, "_c") == 0;
    std::string stem = (e || c) ? n.substr(0, n.size() - 2) : n;
    return std::make_pair(stem, e ? 0 : c ? 1 : 2);
  };
  return key(a) < key(b);
}

constexpr std::array<Coherence, kNumCoherence> kClasses = {Coherence::kC, Coherence::kE,
                                                           Coherence::kN};

Coherence gold_label(const PairRecord& p, size_t row) {
  auto c = parse_coherence(p.label);
  if (!c) {
    throw UserError("data row " + std::to_string(row + 1) + " (task_id \"" + p.task_id +
                    "\"): field \"label\" must be one of E, N, C, got \"" + p.label + "\"");
  }
  return *c;
}

std::string f2(double v) { return fmt::format("{:.2f}", v); }

std::string signed2(double v) {
  std::string s = fmt::format("{:+.2f}", v);
  return s == "-0.00" ? "+0.00" : s;
}

}  // namespace

const Metrics& EvalResult::subset(const std::string& name) const {
  for (const SubsetMetrics& s : subsets) {
    if (s.name == name) return s.metrics;
  }
  throw std::out_of_range("EvalResult: no subset \"" + name + "\"");
}

bool EvalResult::has_subset(const std::string& name) const {
  for (const SubsetMetrics& s : subsets) {
    if (s.name == name) return true;
  }
  return false;
}

std::vector<std::string> EvalResult::subset_names() const {
  std::vector<std::string> names;
  for (const SubsetMetrics& s : subsets) names.push_back(s.name);
  return names;
}

EvalResult evaluate(const std::vector<PairRecord>& data,
                    const std::vector<Coherence>& predictions,
                    const EvalOptions& options) {
  if (data.size() != predictions.size()) {
    throw UserError("evaluate: " + std::to_string(data.size()) + " data rows but " +
                    std::to_string(predictions.size()) + " predictions");
  }
  std::map<std::string, std::vector<Coherence>> gold_by_subset, pred_by_subset;
  auto add = [&](const std::string& subset, Coherence g, Coherence p) {
    gold_by_subset[subset].push_back(g);
    pred_by_subset[subset].push_back(p);
  };

  // Triplets in order of first appearance; each collects its pairs' labels.
  struct TripletLabels {
    bool has_plan = false;
    bool has_observation = false;
    std::vector<Coherence> gold, predicted;
  };
  std::vector<std::string> triplet_order;
  std::map<std::string, TripletLabels> triplets;
  std::vector<std::string> extras = {kRoboFailSubset, kCounterfactualSubset};
  if (options.training_pairs) extras.push_back(kNovelSubset);

  for (size_t i = 0; i < data.size(); ++i) {
    const PairRecord& p = data[i];
    Coherence g = gold_label(p, i);
    Coherence y = predictions[i];
    add("all", g, y);
    if (p.premise_type == "plan") add("plan", g, y);
    if (p.premise_type == "observation") add("observation", g, y);
    if (std::find(options.unseen_task_types.begin(), options.unseen_task_types.end(),
                  p.task_type) != options.unseen_task_types.end()) {
      add("unseen", g, y);
    }
    if (options.training_pairs && !options.training_pairs->count({p.premise, p.hypothesis})) {
      add(kNovelSubset, g, y);
    }
    if (is_counterfactual_pair(p)) {
      add(kCounterfactualSubset, g, y);
      if (const auto family = data::failure_family(p.task_id)) {
        std::string name = kFamilySubsetPrefix + *family;
        if (!gold_by_subset.count(name)) extras.push_back(name);
        add(name, g, y);
      }
    } else {
      add(kRoboFailSubset, g, y);
    }
    auto [it, inserted] = triplets.try_emplace(p.task_id);
    if (inserted) triplet_order.push_back(p.task_id);
    TripletLabels& t = it->second;
    t.has_plan |= p.premise_type == "plan";
    t.has_observation |= p.premise_type == "observation";
    t.gold.push_back(g);
    t.predicted.push_back(y);
  }
  for (const std::string& id : triplet_order) {
    const TripletLabels& t = triplets[id];
    if (t.has_plan && t.has_observation) add("triplet", compose(t.gold), compose(t.predicted));
  }

  EvalResult result;
  std::sort(extras.begin(), extras.end(), extra_before);
  std::vector<std::string> names = kSubsetNames;
  names.insert(names.end(), extras.begin(), extras.end());
  for (const std::string& name : names) {
    result.subsets.push_back({name, compute_metrics(gold_by_subset[name], pred_by_subset[name])});
  }
  return result;
}

namespace {

// The score keys of a subset entry and of its per-class entries: null when the subset is empty
// (no score, rather than a 0.000 that reads as a model that got everything wrong).
constexpr const char* kScoreKeys[] = {"accuracy", "macro_f1", "weighted_f1"};
constexpr const char* kClassScoreKeys[] = {"precision", "recall", "f1"};

}  // namespace

OrderedJson report_json(const EvalResult& result) {
  OrderedJson subsets = OrderedJson::object();
  for (const SubsetMetrics& s : result.subsets) {
    const Metrics& m = s.metrics;
    const auto score = [&](double v) { return m.n == 0 ? OrderedJson(nullptr) : OrderedJson(v); };
    OrderedJson per_class = OrderedJson::object();
    for (Coherence c : kClasses) {
      const ClassMetrics& cm = m.of(c);
      per_class[to_string(c)] = {{"precision", score(cm.precision)},
                                 {"recall", score(cm.recall)},
                                 {"f1", score(cm.f1)},
                                 {"support", cm.support}};
    }
    OrderedJson matrix = OrderedJson::array();
    for (const auto& row : m.confusion) matrix.push_back(row);
    OrderedJson entry;
    entry["n"] = m.n;
    entry["accuracy"] = score(m.accuracy);
    entry["macro_f1"] = score(m.macro_f1);
    entry["weighted_f1"] = score(m.weighted_f1);
    entry["per_class"] = per_class;
    entry["confusion"] = {{"labels", {"C", "E", "N"}}, {"matrix", matrix}};
    subsets[s.name] = entry;
  }
  OrderedJson doc;
  doc["subsets"] = subsets;
  return doc;
}

EvalResult parse_report_json(const Json& doc, const std::string& source) {
  JsonFields top(doc, source);
  const Json& subsets = top.object("subsets");
  top.finish();
  std::vector<std::string> extras;
  for (const auto& item : subsets.items()) {
    const std::string& name = item.key();
    if (std::find(kSubsetNames.begin(), kSubsetNames.end(), name) != kSubsetNames.end()) continue;
    if (name != kNovelSubset && name != kRoboFailSubset && name != kCounterfactualSubset &&
        name.rfind(kFamilySubsetPrefix, 0) != 0) {
      throw UserError(source + ": subsets: unknown subset \"" + name + "\" (expected one of " +
                      fmt::format("{}", fmt::join(kSubsetNames, ", ")) +
                      ", novel, source:robofail, source:counterfactual, family:<family>)");
    }
    extras.push_back(name);
  }
  std::sort(extras.begin(), extras.end(), extra_before);
  std::vector<std::string> names = kSubsetNames;
  names.insert(names.end(), extras.begin(), extras.end());
  EvalResult result;
  for (const std::string& name : names) {
    std::string where = source + ": subsets." + name;
    if (!subsets.contains(name) || !subsets[name].is_object()) {
      throw UserError(where + ": missing (expected an object)");
    }
    // An empty subset's null scores read back as the 0 that Metrics holds for n = 0.
    Json entry = subsets.at(name);
    if (entry.contains("n") && entry["n"] == 0) {
      for (const char* k : kScoreKeys) {
        if (entry.contains(k) && entry[k].is_null()) entry[k] = 0.0;
      }
      if (entry.contains("per_class") && entry["per_class"].is_object()) {
        for (auto& [label, cj] : entry["per_class"].items()) {
          for (const char* k : kClassScoreKeys) {
            if (cj.is_object() && cj.contains(k) && cj[k].is_null()) cj[k] = 0.0;
          }
        }
      }
    }
    JsonFields f(entry, where);
    Metrics m;
    f.require("n", &m.n);
    f.require("accuracy", &m.accuracy);
    f.require("macro_f1", &m.macro_f1);
    f.require("weighted_f1", &m.weighted_f1);
    const Json& per_class = f.object("per_class");
    const Json& confusion = f.object("confusion");
    f.finish();
    JsonFields pc(per_class, where + ".per_class");
    for (Coherence c : kClasses) {
      const Json& cj = pc.object(to_string(c));
      JsonFields cf(cj, where + ".per_class." + to_string(c));
      ClassMetrics& cm = m.per_class[static_cast<int>(c)];
      cf.require("precision", &cm.precision);
      cf.require("recall", &cm.recall);
      cf.require("f1", &cm.f1);
      cf.require("support", &cm.support);
      cf.finish();
    }
    pc.finish();
    JsonFields cf(confusion, where + ".confusion");
    std::vector<std::string> labels;
    std::vector<std::vector<long long>> matrix;
    cf.require("labels", &labels);
    cf.require("matrix", &matrix);
    cf.finish();
    if (labels != std::vector<std::string>{"C", "E", "N"}) {
      throw UserError(where + ".confusion: \"labels\" must be [\"C\", \"E\", \"N\"]");
    }
    if (matrix.size() != kNumCoherence) {
      throw UserError(where + ".confusion: \"matrix\" must have 3 rows");
    }
    for (int g = 0; g < kNumCoherence; ++g) {
      if (matrix[g].size() != kNumCoherence) {
        throw UserError(where + ".confusion: \"matrix\" row " + std::to_string(g) +
                        " must have 3 entries");
      }
      for (int p = 0; p < kNumCoherence; ++p) m.confusion[g][p] = matrix[g][p];
    }
    result.subsets.push_back({name, m});
  }
  return result;
}

namespace {

// One "| name | ⊥ | ⊨ | ⊭ | macro |" row.
std::string f1_row(const std::string& name,
                   const std::array<double, kNumCoherence>& f1,
                   double macro) {
  return "| " + name + " | " + f2(f1[0]) + " | " + f2(f1[1]) + " | " + f2(f1[2]) + " | " +
         f2(macro) + " |\n";
}

std::array<double, kNumCoherence> f1s(const Metrics& m) {
  return {m.per_class[0].f1, m.per_class[1].f1, m.per_class[2].f1};
}

const char* kF1Header =
    "| System | ⊥ (C) F1 | ⊨ (E) F1 | ⊭ (N) F1 | macro-F1 |\n"
    "| --- | ---: | ---: | ---: | ---: |\n";

std::string md_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (ch == '|' || ch == '*' || ch == '_' || ch == '`' || ch == '\\') out += '\\';
    out += ch == '\n' ? ' ' : ch;
  }
  return out;
}

// The table of one subset under its heading, or the sentence that says it is empty.
void append_subset_table(std::string* md,
                         const std::string& heading,
                         const SubsetMetrics& subset,
                         const std::string& ours,
                         const PaperTable* paper,
                         const std::string& system_name) {
  const Metrics& m = subset.metrics;
  *md += "## " + heading + " (n = " + std::to_string(m.n) + ")\n\n";
  if (m.n == 0) {
    *md += markdown_sentence(empty_subset_sentence(subset.name));
    return;
  }
  *md += kF1Header;
  *md += f1_row("**" + ours + "** (this run)", f1s(m), m.macro_f1);
  if (paper != nullptr) {
    for (const PaperRow& r : paper->rows) {
      *md += f1_row(md_escape(r.system) + " (paper)", r.f1, r.macro_f1);
    }
    if (const PaperRow* same = paper_row(*paper, system_name)) {
      *md += "| Δ this run − paper " + md_escape(same->system) + " | " +
             signed2(m.per_class[0].f1 - same->f1[0]) + " | " +
             signed2(m.per_class[1].f1 - same->f1[1]) + " | " +
             signed2(m.per_class[2].f1 - same->f1[2]) + " | " +
             signed2(m.macro_f1 - same->macro_f1) + " |\n";
    }
  }
  *md += "\n";
}

// The subsets beyond the paper's tables, one row each.
void append_extra_subsets(std::string* md, const EvalResult& result, const ReportInfo& info) {
  *md += "## Leakage-aware and per-source subsets (not in the paper)\n\n";
  if (result.has_subset(kNovelSubset)) {
    *md +=
        "`novel`: test pairs whose premise and hypothesis are not both those of a training "
        "pair of `" +
        md_escape(info.training_source) + "`. ";
  } else {
    *md +=
        "`novel` is not reported: no training data was given (`--train`) or recorded in "
        "the model's run_info.json. ";
  }
  *md +=
      "`source:*`: RoboFail (free-text) and counterfactual pairs; `family:*`: counterfactual "
      "pairs by failure family and variant (task_id suffix).\n\n";
  *md += "| Subset | n | ⊥ (C) F1 | ⊨ (E) F1 | ⊭ (N) F1 | macro-F1 |\n";
  *md += "| --- | ---: | ---: | ---: | ---: | ---: |\n";
  std::string empty;  // one sentence per subset without pairs, under the table
  for (const SubsetMetrics& s : result.subsets) {
    if (std::find(kSubsetNames.begin(), kSubsetNames.end(), s.name) != kSubsetNames.end()) {
      continue;
    }
    const Metrics& m = s.metrics;
    if (m.n == 0) {
      empty += markdown_sentence(empty_subset_sentence(s.name));
      continue;
    }
    *md += "| " + md_escape(s.name) + " | " + std::to_string(m.n) + " | " + f2(m.per_class[0].f1) +
           " | " + f2(m.per_class[1].f1) + " | " + f2(m.per_class[2].f1) + " | " + f2(m.macro_f1) +
           " |\n";
  }
  *md += "\n" + empty;
}

}  // namespace

std::string empty_subset_sentence(const std::string& subset) {
  if (subset == "all") return "no test pairs in this test set";
  if (subset == "plan" || subset == "observation") {
    return "no " + subset + " pairs in this test set";
  }
  if (subset == "unseen") return "no pairs of held-out task types in this test set";
  if (subset == "triplet") return "no triplets (a plan and an observation pair) in this test set";
  if (subset == kNovelSubset) {
    return "no novel pairs in this test set (every test pair is in the training data)";
  }
  if (subset == kRoboFailSubset) return "no RoboFail pairs in this test set";
  if (subset == kCounterfactualSubset) return "no counterfactual pairs in this test set";
  return "no pairs of subset " + subset + " in this test set";
}

std::string markdown_sentence(const std::string& line) {
  std::string s = line;
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s + ".\n\n";
}

std::string report_markdown(const EvalResult& result, const ReportInfo& info) {
  std::string ours = md_escape(info.system_name);
  std::string md = "# Coherence evaluation: " + ours + "\n\n";
  if (!info.data_source.empty()) md += "- Data: `" + info.data_source + "`\n";
  if (!info.predictions_source.empty()) {
    md += "- Predictions: `" + info.predictions_source + "`\n";
  }
  md += std::string("- cohex ") + version() + " (commit " + git_commit() + ")\n";
  md += std::string("- Paper numbers: ") + kPaperCitation +
        " (F1 per class and macro-F1, as published, two decimals)\n";
  md += "- Classes: ⊥ = C (contradiction), ⊨ = E (supported), ⊭ = N (not supported)\n\n";

  std::vector<std::string> paper_unseen = data::kPaperUnseenTaskTypes;
  std::vector<std::string> unseen = info.unseen_task_types;
  std::sort(paper_unseen.begin(), paper_unseen.end());
  std::sort(unseen.begin(), unseen.end());
  // The paper's rows only beside the paper's test split; elsewhere one line says why.
  if (!info.paper_split) {
    const std::string test_set = info.test_set.empty() ? info.data_source : info.test_set;
    md += markdown_sentence(paper_rows_absent_line(test_set, result.subset("all").n));
  }
  auto subset = [&](const std::string& name) { return SubsetMetrics{name, result.subset(name)}; };
  for (const PaperTable& t : paper_tables()) {
    const PaperTable* paper = info.paper_split ? &t : nullptr;
    if (t.subset != "unseen") {
      append_subset_table(&md, t.table + ": " + t.description, subset(t.subset), ours, paper,
                          info.system_name);
      continue;
    }
    // Table IV on the split's own held-out task types (its split folder's record); the paper's rows
    // only beside the paper's three.
    const bool paper_rows = unseen == paper_unseen;
    std::string heading = t.table + ": " + data::unseen_caption(info.unseen_task_types);
    if (!info.unseen_source.empty()) heading += ", from " + info.unseen_source;
    append_subset_table(&md, heading, subset(t.subset), ours, paper_rows ? paper : nullptr,
                        info.system_name);
    if (paper != nullptr && !paper_rows && result.subset(t.subset).n > 0) {
      md +=
          "(The paper's rows are not shown: its Table IV holds out make salad, warm water and "
          "store egg.)\n\n";
    }
  }
  append_subset_table(&md,
                      "Triplet level (not in the paper): task_ids with both pairs, labels "
                      "composed by the paper's rule",
                      subset("triplet"), ours, nullptr, info.system_name);

  append_extra_subsets(&md, result, info);

  md += "## Summary\n\n| Subset | n | accuracy | macro-F1 | weighted F1 |\n";
  md += "| --- | ---: | ---: | ---: | ---: |\n";
  for (const SubsetMetrics& s : result.subsets) {
    md += fmt::format("| {} | {} | {:.3f} | {:.3f} | {:.3f} |\n", s.name, s.metrics.n,
                      s.metrics.accuracy, s.metrics.macro_f1, s.metrics.weighted_f1);
  }
  md += "\n## Per-class precision and recall\n\n";
  md += "| Subset | ⊥ P | ⊥ R | ⊨ P | ⊨ R | ⊭ P | ⊭ R |\n";
  md += "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const SubsetMetrics& s : result.subsets) {
    md += "| " + s.name;
    for (const ClassMetrics& cm : s.metrics.per_class) {
      md += fmt::format(" | {:.3f} | {:.3f}", cm.precision, cm.recall);
    }
    md += " |\n";
  }
  md += "\n## Confusion matrices (rows gold, columns predicted)\n\n";
  for (const SubsetMetrics& s : result.subsets) {
    md += "### " + s.name + " (n = " + std::to_string(s.metrics.n) + ")\n\n";
    md += "| gold \\ predicted | ⊥ (C) | ⊨ (E) | ⊭ (N) | support |\n";
    md += "| --- | ---: | ---: | ---: | ---: |\n";
    for (Coherence g : kClasses) {
      const auto& row = s.metrics.confusion[static_cast<int>(g)];
      md += fmt::format("| {} ({}) | {} | {} | {} | {} |\n", coherence_symbol(g), to_string(g),
                        row[0], row[1], row[2], s.metrics.of(g).support);
    }
    md += "\n";
  }
  return md;
}

}  // namespace cohex::eval
