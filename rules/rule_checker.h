#pragma once
// The rule checker: labels a premise/hypothesis pair from its TEXT alone.
// The premise and the explanation are read back into grounded propositions (text_reader.h) and
// judged by the paper's rules (Sec. IV-A, propositions.h): C if some premise proposition
// contradicts a hypothesis proposition, E if some entails one and none contradicts, N
// otherwise. A pair whose text cannot be read gets no label and says why; it is counted, never
// guessed. Run over the authors' CounterFactual pairs it measures how far the paper's rules
// explain their labels; run over generated data it checks that what the generator wrote reads
// back to the label it gave.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json_fields.h"
#include "core/labels.h"
#include "core/pair_record.h"
#include "rules/propositions.h"
#include "rules/text_reader.h"

namespace cohex::rules {

/// How pairs are read and judged.
struct RuleCheckOptions {
  ReaderOptions reader;            // how premises are read
  bool ground_bare_types = true;   // an action's bare type ("stove burner") names the one object
                                   // of that type the observation shows ("first stove burner"),
                                   // as the simulator resolves it (Scene::resolve)
  bool presuppose_carried = true;  // dropped(X) presupposes that the robot carried X when the
                                   // observation does not show what it holds
  bool free_text = false;          // read an explanation no template matches with the
                                   // free-text cues of free_text_reader.h (RoboFail's LLM text)
};

/// The rule label of one pair.
struct RuleCheck {
  std::optional<Coherence> label;    // nullopt: the text could not be read
  std::string reason;                // the propositions that decided, or what was not read
  std::string unread_kind;           // "premise not read", "hypothesis not read", ...; empty
                                     // when read
  std::vector<Proposition> premise;  // the premise's propositions as judged
  std::vector<Proposition> claims;   // the hypothesis' propositions as judged
  std::string form;                  // the explanation template that was read
                                     // (ExplanationReading::form); empty when the
                                     // explanation was not read
};

/// Reads and judges one pair.
RuleCheck check_pair(const PairRecord& pair, const RuleCheckOptions& options = {});

/// The family of a task_id: the suffix after "autogen_" ("wrong_order_e", "missing_c"),
/// "robofail" for RoboFail's ids (ending "_exp"), else "other".
std::string pair_family(const std::string& task_id);

/// Counts for one family (or all pairs).
struct RuleTally {
  int pairs = 0;  // pairs seen
  int read = 0;   // pairs that got a rule label
  int agree = 0;  // pairs whose rule label equals their gold label
  double read_pct() const { return pairs ? 100.0 * read / pairs : 0.0; }
  double agree_pct() const { return pairs ? 100.0 * agree / pairs : 0.0; }  // of all pairs
  double agree_of_read_pct() const { return read ? 100.0 * agree / read : 0.0; }
};

/// Coverage and agreement of a run.
struct RuleCheckSummary {
  RuleTally total;                            // every pair
  std::map<std::string, RuleTally> families;  // per pair_family()
  std::map<std::string, int> unread_kinds;    // RuleCheck::unread_kind → pairs
  std::map<std::string, RuleTally> forms;     // per explanation template read (RuleCheck::form)
};

/// The checks of a list of pairs, with their summary against the pairs' own labels.
struct RuleCheckRun {
  std::vector<RuleCheck> results;  // one per pair, in order
  RuleCheckSummary summary;        // against PairRecord::label
};

/// Checks every pair.
RuleCheckRun check_pairs(const std::vector<PairRecord>& pairs,
                         const RuleCheckOptions& options = {});

/// What `cohex rules` was asked to do.
struct RulesOptions {
  std::string data;        // split TSV or a triplet JSON dataset (.json): read_pairs_file()
  std::string out;         // predictions JSON Lines, written atomically
  std::string report;      // report JSON (summary, unread and disagreeing pairs); "" = none
  RuleCheckOptions check;  // how pairs are read and judged
};

/// One line per pair, in the format `cohex eval --predictions` reads: {"task_id",
/// "premise_type", "label", "rule_read", "rule_reason"}; an unread pair has label "N" and
/// "rule_read": false.
std::string format_rule_predictions(const std::vector<PairRecord>& pairs,
                                    const std::vector<RuleCheck>& results);

/// The report: totals and per-family counts, unread kinds, the pairs and agreement per
/// explanation template read, and every unread or disagreeing pair with its reason.
Json rule_report_json(const std::string& data,
                      const std::vector<PairRecord>& pairs,
                      const RuleCheckRun& run);

/// Reads `data`, checks every pair and writes `out` (and `report`). Bad input is a UserError
/// naming the file, record and field.
RuleCheckRun run_rules(const RulesOptions& options);

/// The summary for stderr: read % and agreement % with the gold labels, in total and per family.
std::string format_rule_summary(const RuleCheckSummary& summary, const std::string& data);

}  // namespace cohex::rules
