#include "rules/text_reader.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "core/error.h"
#include "core/strings.h"
#include "rules/plan_text.h"
#include "rules/text_reader_match.h"
#include "rules/world.h"

namespace cohex::rules {

const char* const kUnnamedArgument = "?";

namespace text_match {

std::string squeeze(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += c;
    }
  }
  if (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::string strip_final_periods(std::string s) {
  while (!s.empty() && (s.back() == '.' || s.back() == ' ')) s.pop_back();
  return s;
}

namespace {

bool ci_at(const std::string& text, size_t pos, const std::string& lit) {
  if (pos + lit.size() > text.size()) return false;
  for (size_t i = 0; i < lit.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(text[pos + i])) !=
        std::tolower(static_cast<unsigned char>(lit[i]))) {
      return false;
    }
  }
  return true;
}

struct Piece {
  bool slot = false;
  char type = 0;     // slot type (see text_reader_match.h)
  std::string text;  // the literal, or the slot's name
};

std::vector<Piece> compile(const std::string& pattern) {
  std::vector<Piece> out;
  size_t i = 0;
  while (i < pattern.size()) {
    if (pattern[i] == '{') {
      size_t close = pattern.find('}', i);
      out.push_back({true, pattern[i + 1], pattern.substr(i + 3, close - i - 3)});
      i = close + 1;
    } else {
      size_t next = pattern.find('{', i);
      if (next == std::string::npos) next = pattern.size();
      out.push_back({false, 0, pattern.substr(i, next - i)});
      i = next;
    }
  }
  return out;
}

void match_from(const std::vector<Piece>& ps,
                size_t i,
                const std::string& text,
                size_t pos,
                std::vector<Bound>* cur,
                std::vector<std::vector<Bound>>* out) {
  if (i == ps.size()) {
    if (pos == text.size()) out->push_back(*cur);
    return;
  }
  const Piece& p = ps[i];
  if (!p.slot) {
    if (ci_at(text, pos, p.text)) match_from(ps, i + 1, text, pos + p.text.size(), cur, out);
    return;
  }
  // A slot takes a non-empty stretch: up to an occurrence of the next literal, or the rest.
  auto bind = [&](size_t end) {
    cur->push_back({p.type, p.text, text.substr(pos, end - pos)});
    match_from(ps, i + 1, text, end, cur, out);
    cur->pop_back();
  };
  if (i + 1 == ps.size()) {
    if (pos < text.size()) bind(text.size());
    return;
  }
  const std::string& next = ps[i + 1].text;
  for (size_t end = pos + 1; end + next.size() <= text.size(); ++end) {
    if (ci_at(text, end, next)) bind(end);
  }
}

}  // namespace

std::vector<std::vector<Bound>> match(const std::string& pattern, const std::string& text) {
  std::vector<std::vector<Bound>> out;
  std::vector<Bound> cur;
  match_from(compile(pattern), 0, text, 0, &cur, &out);
  return out;
}

std::vector<std::string> split_top_level(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(squeeze(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  out.push_back(squeeze(cur));
  return out;
}

}  // namespace text_match

using text_match::squeeze;

namespace {

// Words that never name an object, so that a sentence is never misread as a name ("pot is" in
// "pot is on the left of egg" against the authors' "pot on the left of egg").
const std::set<std::string> kFunctionWords = {
    "a",     "an",    "the",    "is",      "are",     "was",     "were",   "be",    "been",
    "of",    "on",    "in",     "into",    "to",      "at",      "by",     "and",   "or",
    "not",   "no",    "it",     "its",     "this",    "that",    "with",   "from",  "for",
    "has",   "had",   "robot",  "robot's", "nothing", "inside",  "top",    "left",  "right",
    "below", "above", "beside", "gripper", "there",   "because", "failed", "while", "before",
    "after", "did",   "could",  "should"};

bool all_digits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// A name cohex does not know but that reads as one: one to four plain words, none a function word.
bool plausible_unknown_name(const std::string& name) {
  std::vector<std::string> words;
  std::string cur;
  for (char c : name + " ") {
    if (c == ' ') {
      if (!cur.empty()) words.push_back(cur);
      cur.clear();
    } else if (std::isalpha(static_cast<unsigned char>(c))) {
      cur += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else {
      return false;
    }
  }
  if (words.empty() || words.size() > 4) return false;
  return std::none_of(words.begin(), words.end(),
                      [](const std::string& w) { return kFunctionWords.count(w) > 0; });
}

// "moving to x" → "move to x": explanations.cpp's gerund_text read back.
std::optional<std::string> ungerund(const std::string& text) {
  static const std::pair<const char*, const char*> kVerbs[] = {
      {"moving to ", "move to "},  {"picking up ", "pick up "},   {"putting ", "put "},
      {"turning on ", "turn on "}, {"turning off ", "turn off "}, {"opening ", "open "},
      {"closing ", "close "},      {"slicing ", "slice "},        {"cracking ", "crack "},
      {"pouring ", "pour "}};
  std::string l = lower(text);
  for (const auto& [g, v] : kVerbs) {
    if (l.rfind(g, 0) == 0) return std::string(v) + text.substr(std::string(g).size());
  }
  return std::nullopt;
}

// REFLECT's form with known objects only: "(put_in, Mug, CoffeeMachine)".
std::optional<Action> read_thor(const std::string& text) {
  Action a;
  try {
    a = parse_action(text, "text");
  } catch (const UserError&) {
    return std::nullopt;
  }
  auto o = read_object_name(a.object, false);
  if (!o) return std::nullopt;
  a.object = *o;
  if (!a.target.empty()) {
    auto t = read_object_name(a.target, false);
    if (!t) return std::nullopt;
    a.target = *t;
  }
  return a;
}

// The authors' "put_in pot", "toggle_off coffee machine": an action name and its object.
std::optional<Action> read_kind_object(const std::string& text) {
  auto space = text.find(' ');
  if (space == std::string::npos) return std::nullopt;
  std::string name = lower(text.substr(0, space));
  for (int i = 0; i <= static_cast<int>(ActionKind::kPour); ++i) {
    const auto k = static_cast<ActionKind>(i);
    if (name != action_name(k)) continue;
    auto o = read_object_name(text.substr(space + 1), false);
    if (!o) return std::nullopt;
    bool two = is_put(k) || k == ActionKind::kPour;
    return Action{k, *o, two ? kUnnamedArgument : ""};
  }
  return std::nullopt;
}

bool is_clock(const std::string& s) {
  auto colon = s.find(':');
  return colon != std::string::npos && all_digits(s.substr(0, colon)) &&
         s.size() - colon - 1 == 2 && all_digits(s.substr(colon + 1));
}

}  // namespace

std::optional<std::string> read_object_name(const std::string& raw, bool allow_unknown) {
  const std::string s = squeeze(raw);
  if (s.empty()) return std::nullopt;
  // An ai2thor type or id in any case.
  if (s.find(' ') == std::string::npos) {
    std::string base = s, suffix;
    auto dash = s.rfind('-');
    if (dash != std::string::npos && dash > 0 && all_digits(s.substr(dash + 1))) {
      base = s.substr(0, dash);
      suffix = s.substr(dash);
    }
    const std::string lb = lower(base);
    if (lb == "sinkbasin") return "Sink" + suffix;
    for (const auto& t : object_types()) {
      if (lower(t.name) == lb) return t.name + suffix;
    }
  }
  std::string id = id_from_display(s);
  if (type_of_id(id)) return id;
  if (!allow_unknown || !plausible_unknown_name(s)) return std::nullopt;
  // An ai2thor type outside the catalogue: as written when CamelCase ("LaundryHamper"), else
  // the CamelCase of its words ("glass bottle" → "GlassBottle").
  bool camel = s.find(' ') == std::string::npos &&
               std::any_of(s.begin(), s.end(), [](unsigned char c) { return std::isupper(c); });
  return camel ? s : id;
}

Reading<Action> read_action_text(const std::string& raw) {
  const std::string text = squeeze(raw);
  std::optional<Action> a =
      !text.empty() && text.front() == '(' ? read_thor(text) : parse_plan_text(text);
  if (!a) return {std::nullopt, "action \"" + text + "\" not understood"};
  return {a, ""};
}

namespace text_match {

bool parse_slot(const Bound& b, const ReaderOptions& options, Slots* slots) {
  switch (b.type) {
    case 'o':
    case 'p': {
      auto id = read_object_name(b.raw, b.type == 'p' && options.unknown_premise_objects);
      if (!id) return false;
      slots->objects[b.name] = *id;
      return true;
    }
    case 'a': {
      auto a = parse_plan_text(b.raw);
      if (!a) return false;
      slots->actions[b.name] = *a;
      return true;
    }
    case 'g': {
      auto text = ungerund(b.raw);
      auto a = text ? parse_plan_text(*text) : std::nullopt;
      if (!a) return false;
      slots->actions[b.name] = *a;
      return true;
    }
    case 't': {
      auto a = read_thor(squeeze(b.raw));
      if (!a) return false;
      slots->actions[b.name] = *a;
      return true;
    }
    case 'k': {
      auto a = read_kind_object(squeeze(b.raw));
      if (!a) return false;
      slots->actions[b.name] = *a;
      return true;
    }
    case 'n':
      return is_clock(b.raw);
    default:  // 'x' (free text), 's' and 'c' (read by the caller)
      slots->text[b.name] = b.raw;
      return true;
  }
}

}  // namespace text_match

// ---- Observation sentences ----

namespace {

using text_match::Bound;
using text_match::Slots;

enum class ItemKind { kGripperEmpty, kHolding, kRelation, kRelationSwapped, kState, kMention };

struct ItemForm {
  const char* pattern;
  ItemKind kind;
  Pred pred;  // kRelation / kRelationSwapped
};

// episode.cpp's sentences (edge_sentence, state_sentence, the gripper sentence, bare argument
// names) and the authors' variants: "is above", and relations without "is" ("sink on the right
// of side table", "toaster beside shelf"), which their observations use (81 and 43 sentences of
// CounterFactual_generated.json).
const ItemForm kItemForms[] = {
    {"nothing is inside robot gripper", ItemKind::kGripperEmpty, Pred::kGripperEmpty},
    {"{p:x} is inside robot gripper", ItemKind::kHolding, Pred::kHolding},
    {"{p:x} is inside {p:y}", ItemKind::kRelation, Pred::kInside},
    {"{p:x} is on top of {p:y}", ItemKind::kRelation, Pred::kOnTop},
    {"{p:x} is above {p:y}", ItemKind::kRelation, Pred::kOnTop},
    {"{p:x} is below {p:y}", ItemKind::kRelationSwapped, Pred::kOnTop},
    {"{p:x} is on the left of {p:y}", ItemKind::kRelation, Pred::kLeftOf},
    {"{p:x} on the left of {p:y}", ItemKind::kRelation, Pred::kLeftOf},
    {"{p:x} is on the right of {p:y}", ItemKind::kRelationSwapped, Pred::kLeftOf},
    {"{p:x} on the right of {p:y}", ItemKind::kRelationSwapped, Pred::kLeftOf},
    {"{p:x} is beside {p:y}", ItemKind::kRelation, Pred::kBeside},
    {"{p:x} beside {p:y}", ItemKind::kRelation, Pred::kBeside},
    {"{p:x} ({s:s})", ItemKind::kState, Pred::kState},
    {"{p:x}", ItemKind::kMention, Pred::kState},
};

// The state words of a parenthesis: "filled with water and clean" → {filled_water, clean}.
std::optional<std::vector<std::string>> read_state_words(const std::string& inner) {
  static const char* const kWords[] = {"open",         "closed",        "on",         "off",
                                       "filled_water", "filled_coffee", "empty",      "clean",
                                       "dirty",        "sliced",        "not_sliced", "cracked",
                                       "not_cracked",  "cooked",        "not_cooked"};
  std::vector<std::string> phrases;
  for (const auto& part : text_match::split_top_level(inner)) {
    std::string rest = part;
    for (auto pos = lower(rest).find(" and "); pos != std::string::npos;
         pos = lower(rest).find(" and ")) {
      phrases.push_back(squeeze(rest.substr(0, pos)));
      rest = rest.substr(pos + 5);
    }
    phrases.push_back(squeeze(rest));
  }
  std::vector<std::string> out;
  for (const auto& p : phrases) {
    std::string l = lower(p);
    // The authors' "sink (filled with liquid)" (8 sentences, after "pour mug into sink"):
    // read as water, the liquid of every pour in their make-coffee plans.
    if (l == "filled with liquid") l = state_phrase("filled_water");
    std::optional<std::string> word;
    for (const char* w : kWords) {
      if (l == state_phrase(w)) word = w;
    }
    if (!word) return std::nullopt;
    out.push_back(*word);
  }
  if (out.empty()) return std::nullopt;
  return out;
}

Proposition make_fact(Pred pred, std::vector<std::string> objects) {
  Proposition p;
  p.pred = pred;
  p.objects = std::move(objects);
  return p;
}

std::string join_facts(const std::vector<Proposition>& facts) {
  std::string s;
  for (const auto& f : facts) s += (s.empty() ? "" : " ") + f.to_string();
  return s;
}

}  // namespace

Reading<std::vector<Proposition>> read_observation_sentence(const std::string& raw,
                                                            const ReaderOptions& options,
                                                            std::vector<std::string>* objects) {
  const std::string sentence = squeeze(raw);
  std::vector<std::vector<Proposition>> readings;
  std::vector<std::vector<std::string>> named;
  for (const auto& form : kItemForms) {
    for (const auto& bound : text_match::match(form.pattern, sentence)) {
      Slots slots;
      bool ok = true;
      for (const auto& b : bound) ok = ok && text_match::parse_slot(b, options, &slots);
      if (!ok) continue;
      std::vector<Proposition> facts;
      std::string x = slots.objects["x"], y = slots.objects["y"];
      switch (form.kind) {
        case ItemKind::kGripperEmpty:
          facts.push_back(make_fact(Pred::kGripperEmpty, {}));
          break;
        case ItemKind::kHolding:
          facts.push_back(make_fact(Pred::kHolding, {x}));
          break;
        case ItemKind::kRelation:
          facts.push_back(make_fact(form.pred, {x, y}));
          break;
        case ItemKind::kRelationSwapped:
          facts.push_back(make_fact(form.pred, {y, x}));
          break;
        case ItemKind::kState: {
          auto words = read_state_words(slots.text["s"]);
          if (!words) {
            ok = false;
            break;
          }
          for (const auto& w : *words) facts.push_back(make_fact(Pred::kState, {x, w}));
          break;
        }
        case ItemKind::kMention:
          break;
      }
      if (!ok) continue;
      readings.push_back(facts);
      std::vector<std::string> ids;
      if (!x.empty()) ids.push_back(x);
      if (!y.empty()) ids.push_back(y);
      named.push_back(ids);
    }
    // Forms are tried from the most specific; the first that reads decides, so that
    // "pot is inside robot gripper" is never also a relation with an object "robot gripper".
    if (!readings.empty()) break;
  }
  if (readings.empty()) return {std::nullopt, "sentence \"" + sentence + "\" not understood"};
  for (size_t i = 1; i < readings.size(); ++i) {
    if (join_facts(readings[i]) != join_facts(readings[0])) {
      return {std::nullopt, "sentence \"" + sentence + "\" is ambiguous (" +
                                join_facts(readings[0]) + " or " + join_facts(readings[i]) + ")"};
    }
  }
  if (objects) {
    for (const auto& id : named[0]) {
      if (std::find(objects->begin(), objects->end(), id) == objects->end()) {
        objects->push_back(id);
      }
    }
  }
  return {readings[0], ""};
}

Reading<ObservationPremise> read_observation_premise(const std::string& raw,
                                                     const ReaderOptions& options) {
  const std::string text = text_match::strip_final_periods(squeeze(raw));
  auto m = text_match::match("robot attempts to {x:a}. robot sees {x:s}", text);
  if (m.size() != 1) {
    return {std::nullopt,
            "observation premise is not \"Robot attempts to <action>. Robot sees <...>.\""};
  }
  ObservationPremise premise;
  auto attempt = read_action_text(m[0][0].raw);
  if (!attempt) return {std::nullopt, "observation premise: " + attempt.reason};
  premise.attempt = *attempt.value;
  for (const auto& sentence : text_match::split_top_level(m[0][1].raw)) {
    if (sentence.empty()) continue;
    auto facts = read_observation_sentence(sentence, options, &premise.objects);
    if (!facts) return {std::nullopt, "observation premise: " + facts.reason};
    premise.facts.insert(premise.facts.end(), facts.value->begin(), facts.value->end());
  }
  return {premise, ""};
}

Reading<PlanPremise> read_plan_premise(const std::string& raw, const ReaderOptions&) {
  const std::string text = text_match::strip_final_periods(squeeze(raw));
  auto m = text_match::match("to {x:t}, robot has this plan - {x:s}", text);
  if (m.size() != 1) {
    return {std::nullopt, "plan premise is not \"To <task>, robot has this plan - <steps>.\""};
  }
  PlanPremise premise;
  premise.task_type = m[0][0].raw;
  for (const auto& step : text_match::split_top_level(m[0][1].raw)) {
    auto a = read_action_text(step);
    if (!a) return {std::nullopt, "plan premise: step " + a.reason};
    premise.steps.push_back(*a.value);
  }
  return {premise, ""};
}

}  // namespace cohex::rules
