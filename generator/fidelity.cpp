#include "generator/fidelity.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "core/json_fields.h"
#include "core/strings.h"
#include "data/pairs.h"
#include "generator/family_compare.h"
#include "rules/world.h"

namespace cohex::generator {

using data::failure_family;
using data::format_stats_text;
using data::task_type_of;
using rules::display_name;
using rules::object_types;
using rules::ObjectType;
namespace {

const char* const kOrdinalWords[] = {"first", "second",  "third",  "fourth", "fifth",
                                     "sixth", "seventh", "eighth", "ninth",  "tenth"};

// Relations an observation sentence states between two objects, in the wordings of the
// authors' file and of cohex's renderer (generator/episode.cpp).
const char* const kRelations[] = {" is on top of ",       " is inside ",      " is on the left of ",
                                  " is on the right of ", " on the left of ", " on the right of ",
                                  " is below ",           " is above ",       " is next to ",
                                  " is beside ",          " is under "};

// Plan verbs (the authors' plan style, cohex's gerunds) and REFLECT's action names.
const char* const kVerbs[] = {
    "navigate_to_obj", "pick_up",    "put_on",      "put_in",     "toggle_on", "toggle_off",
    "open_obj",        "close_obj",  "slice_obj",   "crack_obj",  "move to",   "pick up",
    "turn on",         "turn off",   "toggle on",   "toggle off", "put",       "open",
    "close",           "pour",       "slice",       "crack",      "moving to", "picking up",
    "putting",         "turning on", "turning off", "opening",    "closing",   "pouring",
    "slicing",         "cracking"};

bool word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
}

// Replaces every whole-word, case-insensitive occurrence of `phrase` in `s` (with `low` its
// lower-cased copy, kept in step) by `slot`; with `ordinal`, an ordinal word before it goes too.
void replace_phrase(std::string* s,
                    std::string* low,
                    const std::string& phrase,
                    const std::string& slot,
                    bool ordinal) {
  const std::string p = lower(phrase);
  size_t pos = 0;
  while ((pos = low->find(p, pos)) != std::string::npos) {
    size_t end = pos + p.size();
    bool starts = pos == 0 || !word_char((*low)[pos - 1]);
    bool ends = end == low->size() || !word_char((*low)[end]);
    if (!starts || !ends) {
      pos = end;
      continue;
    }
    size_t begin = pos;
    if (ordinal) {
      for (const char* w : kOrdinalWords) {
        std::string before = std::string(w) + " ";
        if (begin >= before.size() &&
            low->compare(begin - before.size(), before.size(), before) == 0 &&
            (begin == before.size() || !word_char((*low)[begin - before.size() - 1]))) {
          begin -= before.size();
          break;
        }
      }
    }
    s->replace(begin, end - begin, slot);
    low->replace(begin, end - begin, slot);
    pos = begin + slot.size();
  }
}

// "(put_in, Mug, CoffeeMachine)" → "(<act>, <obj>, <obj>)".
std::string replace_action_tuples(const std::string& s) {
  std::string out;
  size_t i = 0;
  while (i < s.size()) {
    size_t close = s[i] == '(' ? s.find(')', i) : std::string::npos;
    if (close != std::string::npos) {
      std::string inner = s.substr(i + 1, close - i - 1);
      size_t comma = inner.find(", ");
      bool tuple = comma != std::string::npos && comma > 0;
      for (size_t k = 0; tuple && k < comma; ++k) {
        tuple = std::islower(static_cast<unsigned char>(inner[k])) || inner[k] == '_';
      }
      if (tuple) {
        int args = 1;
        for (size_t k = comma + 2; k < inner.size(); ++k) args += inner.compare(k, 2, ", ") == 0;
        out += "(<act>";
        for (int a = 0; a < args; ++a) out += ", <obj>";
        out += ")";
        i = close + 1;
        continue;
      }
    }
    out += s[i++];
  }
  return out;
}

// Strips a leading ordinal word ("fourth stove burner" → "stove burner").
std::string without_ordinal(const std::string& name) {
  for (const char* w : kOrdinalWords) {
    std::string before = std::string(w) + " ";
    if (name.rfind(before, 0) == 0) return name.substr(before.size());
  }
  return name;
}

void add_observation_names(const std::string& sentence, std::set<std::string>* names) {
  auto add = [&](std::string n) {
    n = without_ordinal(lower(n));
    if (!n.empty() && n != "nothing" && n != "robot gripper") names->insert(n);
  };
  for (const char* rel : kRelations) {
    size_t at = sentence.find(rel);
    if (at != std::string::npos) {
      add(sentence.substr(0, at));
      add(sentence.substr(at + std::string(rel).size()));
      return;
    }
  }
  size_t paren = sentence.find(" (");
  if (paren != std::string::npos && !sentence.empty() && sentence.back() == ')') {
    add(sentence.substr(0, paren));
  } else if (sentence.find(' ') == std::string::npos ||
             sentence.find(" is ") == std::string::npos) {
    add(sentence);  // a bare object ("sink")
  }
}

std::string family_of(const Triplet& t) { return failure_family(t.task_id).value_or("(none)"); }

std::string percent(long long part, long long whole) {
  return whole == 0 ? std::string("–") : fmt::format("{:.1f}%", 100.0 * part / whole);
}

}  // namespace

SkeletonLexicon skeleton_lexicon(const std::vector<const std::vector<Triplet>*>& datasets) {
  std::set<std::string> objects, tasks;
  for (const ObjectType& t : object_types()) objects.insert(lower(display_name(t.name)));
  for (const auto* data : datasets) {
    for (const Triplet& t : *data) {
      tasks.insert(task_type_of(t.task_id));
      for (const std::string& s : t.observation) add_observation_names(s, &objects);
    }
  }
  auto longest_first = [](const std::set<std::string>& set) {
    std::vector<std::string> v(set.begin(), set.end());
    std::stable_sort(v.begin(), v.end(), [](const std::string& a, const std::string& b) {
      return a.size() > b.size();
    });
    return v;
  };
  return {longest_first(objects), longest_first(tasks)};
}

std::string sentence_skeleton(const std::string& sentence, const SkeletonLexicon& lexicon) {
  std::string s = replace_action_tuples(sentence);
  std::string low = lower(s);
  for (const std::string& task : lexicon.tasks) replace_phrase(&s, &low, task, "<task>", false);
  for (const std::string& obj : lexicon.objects) replace_phrase(&s, &low, obj, "<obj>", true);
  // A verb is an action word only before an object ("open <obj>", not "(open and turned off)").
  for (const char* verb : kVerbs)
    replace_phrase(&s, &low, std::string(verb) + " <obj>", "<act> <obj>", false);
  return s;
}

FidelityReport compare_datasets(const std::vector<Triplet>& reference,
                                const std::vector<Triplet>& generated,
                                const std::string& reference_source,
                                const std::string& generated_source) {
  const SkeletonLexicon lexicon = skeleton_lexicon({&reference, &generated});
  std::map<std::string, std::set<std::string>> explanations;  // family → skeletons
  std::set<std::string> steps, sentences;
  for (const Triplet& t : generated) {
    explanations[family_of(t)].insert(sentence_skeleton(t.explanation, lexicon));
    for (const auto& p : t.plan_until_failure) steps.insert(sentence_skeleton(p, lexicon));
    for (const auto& o : t.observation) sentences.insert(sentence_skeleton(o, lexicon));
  }
  std::map<std::string, FamilyCoverage> by_family;
  FamilyCoverage total;
  total.family = "all";
  std::map<std::string, long long> missing;  // uncovered skeleton → count
  std::map<std::string, long long> missing_sentences;
  for (const Triplet& t : reference) {
    const std::string family = family_of(t);
    FamilyCoverage& c = by_family[family];
    c.family = family;
    const std::string skeleton = sentence_skeleton(t.explanation, lexicon);
    bool covered = explanations[family].count(skeleton) > 0;
    c.explanations++;
    c.explanations_covered += covered;
    if (!covered) ++missing[family + ": " + skeleton];
    for (const auto& p : t.plan_until_failure) {
      const std::string k = sentence_skeleton(p, lexicon);
      bool hit = steps.count(k) > 0;
      c.plan_steps++;
      c.plan_steps_covered += hit;
      if (!hit) ++missing_sentences["plan step: " + k];
    }
    for (const auto& o : t.observation) {
      const std::string k = sentence_skeleton(o, lexicon);
      bool hit = sentences.count(k) > 0;
      c.observations++;
      c.observations_covered += hit;
      if (!hit) ++missing_sentences["observation: " + k];
    }
  }
  FidelityReport r;
  r.reference_source = reference_source;
  r.generated_source = generated_source;
  r.generated_records = static_cast<long long>(generated.size());
  for (auto& [family, c] : by_family) {
    total.explanations += c.explanations;
    total.explanations_covered += c.explanations_covered;
    total.plan_steps += c.plan_steps;
    total.plan_steps_covered += c.plan_steps_covered;
    total.observations += c.observations;
    total.observations_covered += c.observations_covered;
    r.coverage.push_back(c);
  }
  r.coverage.push_back(total);
  auto most_frequent = [](const std::map<std::string, long long>& counts, size_t n,
                          std::vector<std::string>* out) {
    std::vector<std::pair<long long, std::string>> ranked;
    for (const auto& [skeleton, k] : counts) ranked.emplace_back(-k, skeleton);
    std::sort(ranked.begin(), ranked.end());
    for (size_t i = 0; i < ranked.size() && i < n; ++i) {
      out->push_back(fmt::format("{} × {}", -ranked[i].first, ranked[i].second));
    }
  };
  most_frequent(missing, 20, &r.uncovered);
  most_frequent(missing_sentences, 20, &r.uncovered_sentences);
  r.label_tables = family_comparison_tables(generated, reference, reference_source);
  return r;
}

std::string format_fidelity_text(const FidelityReport& r) {
  std::string out =
      fmt::format("fidelity of {} against {}\n\n", r.generated_source, r.reference_source);
  out += fmt::format("{:<18} {:>8} {:>9} {:>8} {:>9} {:>8} {:>9}\n", "family", "expl.", "covered",
                     "steps", "covered", "obs.", "covered");
  for (const FamilyCoverage& c : r.coverage) {
    out += fmt::format("{:<18} {:>8} {:>9} {:>8} {:>9} {:>8} {:>9}\n", c.family, c.explanations,
                       percent(c.explanations_covered, c.explanations), c.plan_steps,
                       percent(c.plan_steps_covered, c.plan_steps), c.observations,
                       percent(c.observations_covered, c.observations));
  }
  out +=
      "\n(covered: share of the reference's sentences whose skeleton the generated data has; "
      "explanations within the same family)\n";
  if (!r.uncovered.empty()) {
    out += "\nreference explanation skeletons not generated (most frequent first):\n";
    for (const std::string& u : r.uncovered) out += "  " + u + "\n";
  }
  if (!r.uncovered_sentences.empty()) {
    out += "\nreference plan-step and observation skeletons not generated:\n";
    for (const std::string& u : r.uncovered_sentences) out += "  " + u + "\n";
  }
  DatasetStats tables;
  tables.source = r.generated_source + " against " + r.reference_source;
  tables.kind = "triplets";
  tables.records = r.generated_records;
  tables.tables = r.label_tables;
  out += "\n" + format_stats_text(tables);
  return out;
}

std::string format_fidelity_json(const FidelityReport& r) {
  OrderedJson doc;
  doc["reference"] = r.reference_source;
  doc["generated"] = r.generated_source;
  OrderedJson coverage = OrderedJson::object();
  auto share = [](long long part, long long whole) {
    return whole == 0 ? 0.0 : static_cast<double>(part) / static_cast<double>(whole);
  };
  for (const FamilyCoverage& c : r.coverage) {
    coverage[c.family] = {{"explanations", c.explanations},
                          {"explanations_covered", c.explanations_covered},
                          {"explanations_share", share(c.explanations_covered, c.explanations)},
                          {"plan_steps", c.plan_steps},
                          {"plan_steps_covered", c.plan_steps_covered},
                          {"plan_steps_share", share(c.plan_steps_covered, c.plan_steps)},
                          {"observations", c.observations},
                          {"observations_covered", c.observations_covered},
                          {"observations_share", share(c.observations_covered, c.observations)}};
  }
  doc["coverage"] = coverage;
  doc["uncovered"] = r.uncovered;
  doc["uncovered_sentences"] = r.uncovered_sentences;
  return doc.dump(2) + "\n";
}

}  // namespace cohex::generator
