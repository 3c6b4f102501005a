#include "explain/score.h"

#include <fmt/format.h>

#include "eval/svg.h"

namespace cohex::explain {

EpisodeScore score_episode(const Episode& episode, const ExplanationResult& result) {
  EpisodeScore s;
  if (!episode.expected || !result.refined) return s;
  const ExpectedVerdicts& truth = *episode.expected;
  const Refined& r = *result.refined;
  s.scored = true;
  s.presented_text = r.outcome == Outcome::kAsGiven || r.outcome == Outcome::kAfterSearch;
  s.claimed_coherent = r.coherent;
  s.text_truth = truth.text;
  s.truth = s.presented_text ? truth.text : truth.template_text;
  s.critical_error = s.claimed_coherent && s.truth != Coherence::kE;
  s.false_replacement = truth.text == Coherence::kE && !s.presented_text;
  s.presented_coherent = s.claimed_coherent && s.truth == Coherence::kE;
  return s;
}

void ScoreTally::add(const EpisodeScore& s) {
  if (!s.scored) return;
  ++episodes;
  (s.text_truth == Coherence::kE ? text_supported : text_unsupported) += 1;
  critical_errors += s.critical_error;
  false_replacements += s.false_replacement;
  presented_coherent += s.presented_coherent;
}

namespace {

double pct(int n, int of) { return of ? 100.0 * n / of : 0.0; }

}  // namespace

double ScoreTally::critical_pct() const { return pct(critical_errors, text_unsupported); }
double ScoreTally::false_replacement_pct() const { return pct(false_replacements, text_supported); }
double ScoreTally::presented_coherent_pct() const { return pct(presented_coherent, episodes); }

ExplainScore score_explanations(const std::vector<Episode>& episodes,
                                const std::vector<const ExplanationResult*>& results) {
  ExplainScore out;
  for (size_t k = 0; k < episodes.size() && k < results.size(); ++k) {
    const Episode& ep = episodes[k];
    const EpisodeScore s = score_episode(ep, *results[k]);
    ++out.episodes;
    if (!s.scored) {
      ++out.without_truth;
      continue;
    }
    out.total.add(s);
    out.families[ep.failure_type.empty() ? "(none)" : ep.failure_type].add(s);
    out.task_types[ep.task.empty() ? "(none)" : ep.task].add(s);
    out.variants[ep.variant.empty() ? "(none)" : ep.variant].add(s);
  }
  return out;
}

namespace {

OrderedJson tally_json(const ScoreTally& t) {
  return {{"episodes", t.episodes},
          {"texts_supported", t.text_supported},
          {"texts_unsupported", t.text_unsupported},
          {"critical_errors", t.critical_errors},
          {"critical_error_pct", t.critical_pct()},
          {"false_replacements", t.false_replacements},
          {"false_replacement_pct", t.false_replacement_pct()},
          {"presented_coherent", t.presented_coherent},
          {"presented_coherent_pct", t.presented_coherent_pct()}};
}

OrderedJson tallies_json(const std::map<std::string, ScoreTally>& groups) {
  OrderedJson out = OrderedJson::object();
  for (const auto& [name, t] : groups) out[name] = tally_json(t);
  return out;
}

std::string tally_line(const std::string& name, const ScoreTally& t) {
  return fmt::format(
      "{}: {} episodes; critical errors {} of {} unsupported texts ({:.1f}%); false replacements "
      "{} of {} supported texts ({:.1f}%); presented coherent {} ({:.1f}%)\n",
      name, t.episodes, t.critical_errors, t.text_unsupported, t.critical_pct(),
      t.false_replacements, t.text_supported, t.false_replacement_pct(), t.presented_coherent,
      t.presented_coherent_pct());
}

std::string tally_rows(const std::string& group, const std::map<std::string, ScoreTally>& rows) {
  std::string h;
  for (const auto& [name, t] : rows) {
    h += fmt::format(
        "<tr><td>{}</td><td>{}</td><td class=\"n\">{}</td><td class=\"n\">{} of {} ({:.1f}%)</td>"
        "<td class=\"n\">{} of {} ({:.1f}%)</td><td class=\"n\">{} ({:.1f}%)</td></tr>\n",
        group, eval::xml_escape(name), t.episodes, t.critical_errors, t.text_unsupported,
        t.critical_pct(), t.false_replacements, t.text_supported, t.false_replacement_pct(),
        t.presented_coherent, t.presented_coherent_pct());
  }
  return h;
}

}  // namespace

OrderedJson score_json(const ExplainScore& score) {
  OrderedJson out;
  out["episodes"] = score.episodes;
  out["without_ground_truth"] = score.without_truth;
  if (score.total.episodes == 0) return out;
  out["total"] = tally_json(score.total);
  out["families"] = tallies_json(score.families);
  out["task_types"] = tallies_json(score.task_types);
  out["variants"] = tallies_json(score.variants);
  return out;
}

std::string format_score(const ExplainScore& score) {
  if (score.total.episodes == 0) {
    return "explain: no episode carries ground truth (\"expected\"): outcomes only, not "
           "scored\n";
  }
  std::string out;
  if (score.without_truth > 0) {
    out += fmt::format("explain: {} of {} episodes carry no ground truth and are not scored\n",
                       score.without_truth, score.episodes);
  }
  out += "explain: " + tally_line("scored", score.total);
  for (const auto& [name, t] : score.families) out += "explain:   " + tally_line(name, t);
  return out;
}

std::string score_html(const ExplainScore& score) {
  if (score.total.episodes == 0) {
    return "<p>No episode carries ground truth: the outcomes are not scored.</p>\n";
  }
  std::string h =
      "<h3>Scored against the ground truth</h3>\n<p>A <b>critical error</b> presents as coherent "
      "an explanation the ground truth does not support (the given text contradicted or not "
      "supported by construction, accepted at the failure step or at another key frame); a "
      "<b>false replacement</b> replaces a supported text by the template; <b>presented "
      "coherent</b> counts the episodes that end with an explanation presented as coherent that "
      "the ground truth supports.</p>\n";
  if (score.without_truth > 0) {
    h += fmt::format("<p>{} of {} episodes carry no ground truth and are not scored.</p>\n",
                     score.without_truth, score.episodes);
  }
  h += "<table>\n<tr><th>group</th><th>name</th><th>episodes</th><th>critical errors</th>"
       "<th>false replacements</th><th>presented coherent</th></tr>\n";
  h += tally_rows("all", {{"episodes", score.total}});
  h += tally_rows("family", score.families);
  h += tally_rows("task type", score.task_types);
  h += tally_rows("variant", score.variants);
  return h + "</table>\n";
}

}  // namespace cohex::explain
