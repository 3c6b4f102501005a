#include "pipeline/aggregate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>

#include "core/run_info.h"
#include "eval/metrics.h"
#include "eval/paper_numbers.h"
#include "pipeline/run_fingerprint.h"

namespace cohex::pipeline {
namespace {

constexpr Coherence kOrder[] = {Coherence::kC, Coherence::kE, Coherence::kN};

// F1 of class `c` (or macro-F1 when c is nullopt) of subset `subset` in every run.
std::vector<double> collect(const SystemResult& s,
                            const std::string& subset,
                            std::optional<Coherence> c) {
  std::vector<double> out;
  for (const auto& r : s.runs) {
    const eval::Metrics& m = r.eval.subset(subset);
    out.push_back(c ? m.of(*c).f1 : m.macro_f1);
  }
  return out;
}

std::string cell(const std::vector<double>& values) {
  MeanStd ms = mean_std(values);
  if (values.size() <= 1) return fmt::format("{:.2f}", ms.mean);
  return fmt::format("{:.2f} ± {:.2f}", ms.mean, ms.std);
}

// The subsets the runs report (every run of an experiment has the same: one test split, one
// `novel` reference), in report order; the paper's when nothing ran.
std::vector<std::string> subset_names_of(const ExperimentSummary& summary) {
  for (const auto& s : summary.systems) {
    if (!s.skipped && !s.runs.empty()) return s.runs.front().eval.subset_names();
  }
  return eval::kSubsetNames;
}

bool is_paper_subset(const std::string& name) {
  return std::find(eval::kSubsetNames.begin(), eval::kSubsetNames.end(), name) !=
         eval::kSubsetNames.end();
}

std::vector<Coherence> gold_of(const std::vector<PairRecord>& test) {
  std::vector<Coherence> gold;
  gold.reserve(test.size());
  for (const auto& p : test) gold.push_back(*parse_coherence(p.label));
  return gold;
}

// The subsets beyond the paper: novel and the sources with per-class cells, then the
// failure families as one macro-F1 table (rows families, columns systems).
void append_extra_subsets(std::string* md, const ExperimentSummary& summary) {
  std::vector<std::string> families;
  const SystemResult* first = nullptr;
  for (const auto& s : summary.systems) {
    if (!s.skipped && !s.runs.empty() && first == nullptr) first = &s;
  }
  if (first == nullptr) return;
  auto n_of = [&](const std::string& name) { return first->runs.front().eval.subset(name).n; };
  for (const auto& name : subset_names_of(summary)) {
    if (is_paper_subset(name)) continue;
    if (name.rfind(eval::kFamilySubsetPrefix, 0) == 0) {
      families.push_back(name);
      continue;
    }
    if (n_of(name) == 0) {
      *md += fmt::format("## `{}` (n = 0)\n\n", name) +
             eval::markdown_sentence(eval::empty_subset_sentence(name));
      continue;
    }
    if (name == eval::kNovelSubset) {
      *md += fmt::format(
          "## `novel` — test pairs that no system trained on (n = {})\n\n"
          "Test pairs whose premise and hypothesis are not both those of a pair in the "
          "training split, the generated data or an added file (the paper's test split "
          "shares 91 pairs with its train.csv).\n\n",
          n_of(name));
    } else {
      *md += fmt::format("## `{}` (n = {})\n\n", name, n_of(name));
    }
    *md += "| System | ⊥ (C) | ⊨ (E) | ⊭ (N) | Macro-F1 |\n|---|---|---|---|---|\n";
    for (const auto& s : summary.systems) {
      if (s.skipped) continue;
      *md +=
          fmt::format("| {} | {} | {} | {} | {} |\n", s.name, cell(collect(s, name, Coherence::kC)),
                      cell(collect(s, name, Coherence::kE)), cell(collect(s, name, Coherence::kN)),
                      cell(collect(s, name, std::nullopt)));
    }
    *md += "\n";
  }
  if (families.empty()) return;
  *md += "## Counterfactual test pairs by failure family (macro-F1)\n\n| Family | n |";
  std::string rule = "|---|---|";
  for (const auto& s : summary.systems) {
    if (s.skipped) continue;
    *md += " " + s.name + " |";
    rule += "---|";
  }
  *md += "\n" + rule + "\n";
  for (const auto& name : families) {
    *md += fmt::format("| {} | {} |", name.substr(std::string(eval::kFamilySubsetPrefix).size()),
                       n_of(name));
    for (const auto& s : summary.systems) {
      if (!s.skipped) *md += " " + cell(collect(s, name, std::nullopt)) + " |";
    }
    *md += "\n";
  }
  *md += "\n";
}

}  // namespace

MeanStd mean_std(const std::vector<double>& values) {
  MeanStd r;
  if (values.empty()) return r;
  double sum = 0.0;
  for (double v : values) sum += v;
  r.mean = sum / values.size();
  if (values.size() > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - r.mean) * (v - r.mean);
    r.std = std::sqrt(ss / (values.size() - 1));
  }
  return r;
}

namespace {

// The 2.5th and 97.5th percentiles, by linear interpolation between order statistics
// (numpy's default).
std::pair<double, double> central_95(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  auto pct = [&](double q) {
    double pos = q * (values.size() - 1);
    size_t lo = static_cast<size_t>(std::floor(pos));
    size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - lo) * (values[hi] - values[lo]);
  };
  return {pct(0.025), pct(0.975)};
}

}  // namespace

namespace {

// One bootstrap resample of the examples `kept` (indices into gold), drawn as `engine() % n`,
// and the mean over runs of each run's macro-F1 on it: what both intervals below score.
class Resample {
 public:
  Resample(const std::vector<Coherence>& gold, std::vector<size_t> kept)
      : gold_(gold),
        kept_(std::move(kept)),
        idx_(kept_.size()),
        g_(kept_.size()),
        p_(kept_.size()) {}

  void draw(std::mt19937_64* engine) {
    const size_t n = kept_.size();
    for (size_t i = 0; i < n; ++i) idx_[i] = kept_[(*engine)() % n];
    for (size_t i = 0; i < n; ++i) g_[i] = gold_[idx_[i]];
  }

  double mean_macro_f1(const std::vector<std::vector<Coherence>>& runs) {
    double total = 0.0;
    for (const auto& run : runs) {
      for (size_t i = 0; i < idx_.size(); ++i) p_[i] = run[idx_[i]];
      total += eval::compute_metrics(g_, p_).macro_f1;
    }
    return total / runs.size();
  }

 private:
  const std::vector<Coherence>& gold_;
  std::vector<size_t> kept_;
  std::vector<size_t> idx_;
  std::vector<Coherence> g_, p_;
};

// The central 95% of `score` over `samples` resamples of the examples `kept`.
std::pair<double, double> bootstrap_interval(const std::vector<Coherence>& gold,
                                             std::vector<size_t> kept,
                                             int samples,
                                             unsigned long long seed,
                                             const std::function<double(Resample&)>& score) {
  std::mt19937_64 engine(seed);
  Resample resample(gold, std::move(kept));
  std::vector<double> scores;
  scores.reserve(samples);
  for (int s = 0; s < samples; ++s) {
    resample.draw(&engine);
    scores.push_back(score(resample));
  }
  return central_95(std::move(scores));
}

}  // namespace

std::pair<double, double> bootstrap_macro_f1(const std::vector<Coherence>& gold,
                                             const std::vector<std::vector<Coherence>>& runs,
                                             int samples,
                                             unsigned long long seed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (samples <= 0 || gold.empty() || runs.empty()) return {nan, nan};
  std::vector<size_t> all(gold.size());
  std::iota(all.begin(), all.end(), 0);
  return bootstrap_interval(gold, std::move(all), samples, seed,
                            [&](Resample& r) { return r.mean_macro_f1(runs); });
}

std::pair<double, double> bootstrap_macro_f1_difference(
    const std::vector<Coherence>& gold,
    const std::vector<std::vector<Coherence>>& a,
    const std::vector<std::vector<Coherence>>& b,
    const std::vector<bool>& keep,
    int samples,
    unsigned long long seed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<size_t> kept;
  for (size_t i = 0; i < gold.size(); ++i) {
    if (keep.empty() || keep[i]) kept.push_back(i);
  }
  if (samples <= 0 || kept.empty() || a.empty() || b.empty()) return {nan, nan};
  return bootstrap_interval(gold, std::move(kept), samples, seed,
                            [&](Resample& r) { return r.mean_macro_f1(b) - r.mean_macro_f1(a); });
}

namespace {

// The effect of each system against the first one that ran (an ablation's reference row): the
// difference of the seed-mean macro-F1 on Table I (all pairs) and Table IV (the unseen task types),
// with paired bootstrap CIs.
struct Effect {
  std::string subset;  // "all" or "unseen"
  double delta = 0.0;  // mean macro-F1 of the system minus the reference's
  std::pair<double, double> ci;
};

const SystemResult* reference_system(const ExperimentSummary& summary) {
  for (const auto& s : summary.systems) {
    if (!s.skipped && !s.runs.empty()) return &s;
  }
  return nullptr;
}

std::vector<Effect> effects_against(const ExperimentSummary& summary,
                                    const SystemResult& ref,
                                    const SystemResult& s) {
  const auto gold = gold_of(summary.test);
  std::vector<bool> unseen(summary.test.size());
  for (size_t i = 0; i < summary.test.size(); ++i) {
    const auto& types = summary.unseen.types;
    unseen[i] = std::find(types.begin(), types.end(), summary.test[i].task_type) != types.end();
  }
  auto preds = [](const SystemResult& x) {
    std::vector<std::vector<Coherence>> out;
    for (const auto& r : x.runs) out.push_back(r.predictions);
    return out;
  };
  std::vector<Effect> out;
  for (const char* subset : {"all", "unseen"}) {
    const auto a = collect(ref, subset, std::nullopt);
    const auto b = collect(s, subset, std::nullopt);
    if (a.empty() || b.empty()) continue;
    Effect e;
    e.subset = subset;
    e.delta = mean_std(b).mean - mean_std(a).mean;
    e.ci = bootstrap_macro_f1_difference(
        gold, preds(ref), preds(s), std::string(subset) == "all" ? std::vector<bool>{} : unseen,
        summary.bootstrap_samples);
    out.push_back(e);
  }
  return out;
}

}  // namespace

OrderedJson results_json(const ExperimentSummary& summary) {
  OrderedJson out;
  out["name"] = summary.name;
  out["description"] = summary.description;
  out["cohex_version"] = version();
  out["git_commit"] = git_commit();
  out["test"] = summary.test_source;
  const auto gold = gold_of(summary.test);
  OrderedJson systems = OrderedJson::array();
  const SystemResult* ref = reference_system(summary);
  for (const auto& s : summary.systems) {
    OrderedJson js;
    js["name"] = s.name;
    js["mode"] = mode_name(s.mode);
    js["hub_id"] = s.hub_id;
    if (!s.init.empty()) js["init"] = s.init;
    if (s.skipped) {
      js["skipped"] = true;
      js["reason"] = s.skip_reason;
      systems.push_back(js);
      continue;
    }
    js["seeds"] = OrderedJson::array();
    for (const auto& r : s.runs) js["seeds"].push_back(r.seed);
    OrderedJson subsets;
    for (const auto& name : subset_names_of(summary)) {
      OrderedJson sub;
      sub["n"] = s.runs.empty() ? 0 : s.runs.front().eval.subset(name).n;
      for (Coherence c : kOrder) {
        auto v = collect(s, name, c);
        MeanStd ms = mean_std(v);
        sub["f1"][to_string(c)] = {{"mean", ms.mean}, {"std", ms.std}, {"values", v}};
      }
      auto v = collect(s, name, std::nullopt);
      MeanStd ms = mean_std(v);
      sub["macro_f1"] = {{"mean", ms.mean}, {"std", ms.std}, {"values", v}};
      subsets[name] = sub;
    }
    js["subsets"] = subsets;
    std::vector<std::vector<Coherence>> preds;
    for (const auto& r : s.runs) preds.push_back(r.predictions);
    auto ci = bootstrap_macro_f1(gold, preds, summary.bootstrap_samples);
    if (!std::isnan(ci.first)) {
      js["macro_f1_ci95"] = {ci.first, ci.second};
      js["bootstrap_samples"] = summary.bootstrap_samples;
    }
    if (!s.notes.empty()) js["notes"] = s.notes;
    js["runs"] = OrderedJson::array();
    for (const auto& r : s.runs) js["runs"].push_back(r.dir);
    OrderedJson train_s = OrderedJson::array();
    bool any_time = false;
    for (const auto& r : s.runs) {
      any_time |= r.train_s >= 0;
      train_s.push_back(r.train_s >= 0 ? OrderedJson(r.train_s) : OrderedJson());
    }
    if (any_time) js["train_seconds"] = train_s;
    // Each run's fingerprint (its training's settings and inputs), where it trained.
    if (std::any_of(s.runs.begin(), s.runs.end(),
                    [](const RunResult& r) { return !r.fingerprint.is_null(); })) {
      js["fingerprints"] = OrderedJson::array();
      for (const auto& r : s.runs) {
        js["fingerprints"].push_back(
            r.fingerprint.is_null() ? OrderedJson() : OrderedJson::parse(r.fingerprint.dump()));
      }
    }
    if (ref && ref != &s && !s.skipped && !s.runs.empty()) {
      OrderedJson effect;
      effect["against"] = ref->name;
      for (const Effect& e : effects_against(summary, *ref, s)) {
        effect[e.subset] = {{"delta_macro_f1", e.delta}};
        if (!std::isnan(e.ci.first)) effect[e.subset]["ci95"] = {e.ci.first, e.ci.second};
      }
      js["effect"] = effect;
    }
    systems.push_back(js);
  }
  out["systems"] = systems;
  out["unseen_task_types"] = {{"types", summary.unseen.types}, {"from", summary.unseen.source}};
  out["config"] = summary.config;
  return out;
}

namespace {

// The "Source" cell of a system's row: how many runs it averages, whether the rule checker
// labels first, and the --init folder it started from.
std::string source_of(const SystemResult& s) {
  std::string seeds = s.mode == SystemMode::kRules ? "rules"
                      : s.runs.size() == 1         ? "1 run"
                                                   : fmt::format("{} seeds", s.runs.size());
  if (s.mode == SystemMode::kHybrid) seeds = "rules, else " + seeds;
  if (!s.init.empty()) seeds += "; init " + s.init;
  return seeds;
}

// One table per paper table (Tables I–IV) and the triplet level: every system that ran, the
// paper's rows beside them on the paper's split.
std::string paper_tables_markdown(const ExperimentSummary& summary) {
  std::string md;
  bool any_ran = false;
  for (const auto& s : summary.systems) any_ran |= !s.skipped;
  const SystemResult* first = reference_system(summary);
  for (const auto& name : eval::kSubsetNames) {
    const eval::PaperTable* paper = summary.paper_split ? eval::paper_table_for(name) : nullptr;
    // Table IV is on the split's own held-out task types (those its test split holds out); the
    // paper's rows are its three and are printed only beside those.
    const bool unseen = name == "unseen";
    const bool paper_rows = paper && (!unseen || summary.unseen.paper);
    if (const eval::PaperTable* table = eval::paper_table_for(name)) {
      md += fmt::format("## {} — {}\n\n", table->table,
                        unseen ? data::unseen_caption(summary.unseen.types) : table->description);
      if (unseen) md += fmt::format("Held-out task types from {}.\n\n", summary.unseen.source);
    } else {
      md += "## Triplet level (plan and observation pairs composed; not in the paper)\n\n";
    }
    if (first != nullptr && first->runs.front().eval.subset(name).n == 0) {
      md += eval::markdown_sentence(eval::empty_subset_sentence(name));
      continue;
    }
    md += "| System | Source | ⊥ (C) | ⊨ (E) | ⊭ (N) | Macro-F1 |\n|---|---|---|---|---|---|\n";
    for (const auto& s : summary.systems) {
      if (s.skipped) continue;
      md +=
          fmt::format("| {} | cohex ({}) | {} | {} | {} | {} |\n", s.name, source_of(s),
                      cell(collect(s, name, Coherence::kC)), cell(collect(s, name, Coherence::kE)),
                      cell(collect(s, name, Coherence::kN)), cell(collect(s, name, std::nullopt)));
    }
    if (paper_rows) {
      for (const auto& row : paper->rows) {
        md += fmt::format("| {} | paper | {:.2f} | {:.2f} | {:.2f} | {:.2f} |\n", row.system,
                          row.f1[0], row.f1[1], row.f1[2], row.macro_f1);
      }
    }
    if (paper && !paper_rows) {
      md +=
          "\n(the paper's rows are not shown: its Table IV holds out make salad, warm water "
          "and store egg)\n";
    }
    if (!any_ran) md += "\n(no system ran: see the skipped systems below)\n";
    md += "\n";
  }
  return md;
}

// The macro-F1 95% bootstrap interval of every system that ran (Table I subset).
std::string confidence_intervals_markdown(const ExperimentSummary& summary) {
  const auto gold = gold_of(summary.test);
  std::string md = "## Macro-F1 confidence intervals (Table I subset)\n\n";
  md += fmt::format(
      "95% percentile bootstrap over the {} test pairs, {} resamples, averaged over seeds.\n\n",
      summary.test.size(), summary.bootstrap_samples);
  md += "| System | Macro-F1 | 95% CI |\n|---|---|---|\n";
  for (const auto& s : summary.systems) {
    if (s.skipped) continue;
    std::vector<std::vector<Coherence>> preds;
    for (const auto& r : s.runs) preds.push_back(r.predictions);
    auto ci = bootstrap_macro_f1(gold, preds, summary.bootstrap_samples);
    md += fmt::format("| {} | {} | {} |\n", s.name, cell(collect(s, "all", std::nullopt)),
                      std::isnan(ci.first) ? std::string("–")
                                           : fmt::format("[{:.3f}, {:.3f}]", ci.first, ci.second));
  }
  return md + "\n";
}

// Each system against the first (an ablation row against its reference, listed first); "" when
// there is no other row.
std::string effects_markdown(const ExperimentSummary& summary) {
  const SystemResult* ref = reference_system(summary);
  if (!ref) return "";
  std::string rows;
  for (const auto& s : summary.systems) {
    if (&s == ref || s.skipped || s.runs.empty()) continue;
    std::string cells;
    const std::vector<Effect> effects = effects_against(summary, *ref, s);
    for (const char* subset : {"all", "unseen"}) {
      std::string c = "–";
      for (const Effect& e : effects) {
        if (e.subset != subset) continue;
        c = fmt::format("{:+.3f}", e.delta);
        if (!std::isnan(e.ci.first))
          c += fmt::format(" [{:+.3f}, {:+.3f}]", e.ci.first, e.ci.second);
      }
      cells += " " + c + " |";
    }
    rows += "| " + s.name + " |" + cells + "\n";
  }
  if (rows.empty()) return "";
  std::string md = fmt::format("## Effect against {}\n\n", ref->name);
  md += fmt::format(
      "Macro-F1 of each row minus {}'s (means over seeds), with a paired 95% percentile "
      "bootstrap over the test pairs ({} resamples; both rows scored on the same resamples, "
      "each as the mean over its seeds).\n\n",
      ref->name, summary.bootstrap_samples);
  return md + "| System | Δ Table I | Δ Table IV |\n|---|---|---|\n" + rows + "\n";
}

// Wall time of each system's training runs, where the runs recorded it; "" when none did.
std::string wall_times_markdown(const ExperimentSummary& summary) {
  std::string times;
  for (const auto& s : summary.systems) {
    std::vector<double> v;
    for (const auto& r : s.runs) {
      if (r.train_s >= 0) v.push_back(r.train_s);
    }
    if (v.empty()) continue;
    const MeanStd ms = mean_std(v);
    times += fmt::format("| {} | {} of {} | {:.0f} ± {:.0f} | {:.0f} |\n", s.name, v.size(),
                         s.runs.size(), ms.mean, ms.std, std::accumulate(v.begin(), v.end(), 0.0));
  }
  if (times.empty()) return "";
  return "## Wall time of the training runs\n\n"
         "Seconds, measured by the run that trained each seed (a resumed training counts its "
         "last part only).\n\n"
         "| System | runs timed | seconds per run | seconds in all |\n|---|---|---|---|\n" +
         times + "\n";
}

// Which training each fine-tuned row reports: its runs' fingerprints (the full ones are in
// results.json and each run's fingerprint.json); "" when no run trained.
std::string fingerprints_markdown(const ExperimentSummary& summary) {
  std::string fingerprints;
  for (const auto& s : summary.systems) {
    std::vector<std::string> ids;
    for (const auto& r : s.runs) {
      if (!r.fingerprint.is_null()) {
        ids.push_back(fmt::format("seed {} `{}`", r.seed, fingerprint_id(r.fingerprint)));
      }
    }
    if (!ids.empty()) fingerprints += fmt::format("| {} | {} |\n", s.name, fmt::join(ids, ", "));
  }
  if (fingerprints.empty()) return "";
  return "## Run fingerprints\n\n"
         "What each training was made from (settings, data and init by content, cohex version); "
         "a rerun reuses a run only when its fingerprint matches.\n\n"
         "| System | runs |\n|---|---|\n" +
         fingerprints + "\n";
}

// The skipped systems with what to download where, then every system's notes; each section only
// when it has a line.
std::string skipped_and_notes_markdown(const ExperimentSummary& summary) {
  std::string md;
  bool any_skipped = false;
  for (const auto& s : summary.systems) any_skipped |= s.skipped;
  if (any_skipped) {
    md += "## Skipped systems\n\n";
    for (const auto& s : summary.systems) {
      if (s.skipped) md += fmt::format("- **{}**: {}\n", s.name, s.skip_reason);
    }
    md += "\n";
  }
  bool any_note = false;
  for (const auto& s : summary.systems) any_note |= !s.notes.empty();
  if (any_note) {
    md += "## Notes\n\n";
    for (const auto& s : summary.systems) {
      for (const auto& n : s.notes) md += "- " + n + "\n";
    }
    md += "\n";
  }
  return md;
}

}  // namespace

std::string results_markdown(const ExperimentSummary& summary) {
  std::string md = fmt::format("# Experiment `{}`\n\n", summary.name);
  if (!summary.description.empty()) md += summary.description + "\n\n";
  md += fmt::format("Test split: `{}` ({} pairs). cohex {} (git {}).\n\n", summary.test_source,
                    summary.test.size(), version(), git_commit());
  // The paper's rows only beside the paper's test split; elsewhere one line says why.
  if (!summary.paper_split) {
    md += eval::markdown_sentence(eval::paper_rows_absent_line(
        summary.test_source, static_cast<long long>(summary.test.size())));
  }
  md += paper_tables_markdown(summary);
  append_extra_subsets(&md, summary);
  md += confidence_intervals_markdown(summary);
  md += effects_markdown(summary);
  md += wall_times_markdown(summary);
  md += fingerprints_markdown(summary);
  md += skipped_and_notes_markdown(summary);
  md += fmt::format("Paper numbers: {}.\n\n", eval::kPaperCitation);
  md += "## Configuration\n\n```json\n" + summary.config.dump(2) + "\n```\n";
  return md;
}

}  // namespace cohex::pipeline
