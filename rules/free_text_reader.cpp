#include "rules/free_text_reader.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "rules/plan_text.h"
#include "rules/text_reader_match.h"
#include "rules/world.h"

namespace cohex::rules {

const char* const kFailingStep = "<failing step>";

bool is_failing_step(const Action& a) { return a.object == kFailingStep; }

namespace {

using Words = std::vector<std::string>;

// Words that end a phrase: a cue's phrase never reads across them.
const std::set<std::string>& boundaries() {
  static const std::set<std::string> kWords = {
      ",",       ".",         ";",       ":",     "because", "and",   "but",  "as",
      "after",   "before",    "instead", "which", "so",      "while", "when", "then",
      "leading", "resulting", "since",   "due",   "that",    "to",    "from"};
  return kWords;
}

bool is_article(const std::string& w) {
  return w == "the" || w == "a" || w == "an" || w == "some" || w == "its" || w == "their";
}

// Lower case; "robot's" → "robot"; punctuation as words of its own; clock times and
// "successfully"-type adverbs dropped (they qualify a claim without changing it).
Words tokenize(const std::string& raw) {
  static const std::set<std::string> kDropped = {
      "successfully", "properly", "correctly", "mistakenly", "accidentally", "actually", "again"};
  std::string s;
  for (char c : raw) {
    unsigned char u = static_cast<unsigned char>(c);
    if (c == ',' || c == '.' || c == ';' || c == ':' || c == '(' || c == ')' || c == '!') {
      s += ' ';
      s += c;
      s += ' ';
    } else {
      s += static_cast<char>(std::tolower(u));
    }
  }
  Words out;
  std::string w;
  auto flush = [&]() {
    if (w.empty()) return;
    if (w.size() > 2 && w.compare(w.size() - 2, 2, "'s") == 0) w.resize(w.size() - 2);
    // "00 : 39" was split at its colon; a run of digits is never a name.
    bool digits = std::all_of(w.begin(), w.end(), [](unsigned char c) { return std::isdigit(c); });
    if (!digits && !kDropped.count(w)) out.push_back(w);
    w.clear();
  };
  for (char c : s) {
    if (c == ' ') {
      flush();
    } else {
      w += c;
    }
  }
  flush();
  // "at 00:39" leaves "at :"; drop the pair.
  Words clean;
  for (size_t i = 0; i < out.size(); ++i) {
    if (out[i] == "at" && i + 1 < out.size() && out[i + 1] == ":") {
      ++i;
      continue;
    }
    if (out[i] == ":" && i > 0 && out[i - 1] == "at") continue;
    clean.push_back(out[i]);
  }
  return clean;
}

std::string join(const Words& w, size_t from, size_t to) {
  std::string s;
  for (size_t i = from; i < to && i < w.size(); ++i) s += (s.empty() ? "" : " ") + w[i];
  return s;
}

bool at(const Words& w, size_t i, const Words& phrase) {
  if (i + phrase.size() > w.size()) return false;
  for (size_t k = 0; k < phrase.size(); ++k) {
    if (w[i + k] != phrase[k]) return false;
  }
  return true;
}

// An object name starting at i: the longest run of up to four words (after articles) that
// the catalogue knows. Sets *end past it.
std::optional<std::string> object_after(const Words& w, size_t i, size_t* end = nullptr) {
  while (i < w.size() && is_article(w[i])) ++i;
  for (size_t n = std::min<size_t>(4, w.size() - std::min(i, w.size())); n >= 1; --n) {
    bool crosses = false;
    for (size_t k = i; k < i + n; ++k) crosses = crosses || boundaries().count(w[k]) > 0;
    if (crosses) continue;
    if (auto id = read_object_name(join(w, i, i + n), false)) {
      if (end) *end = i + n;
      return id;
    }
  }
  return std::nullopt;
}

// An object name ending just before i: the longest run of up to four words that reads.
std::optional<std::string> object_before(const Words& w, size_t i) {
  size_t stop = i;
  while (stop > 0 && (w[stop - 1] == "that" || w[stop - 1] == "which")) --stop;
  for (size_t n = std::min<size_t>(4, stop); n >= 1; --n) {
    size_t from = stop - n;
    while (from < stop && is_article(w[from])) ++from;
    if (from == stop) continue;
    bool crosses = false;
    for (size_t k = from; k < stop; ++k) crosses = crosses || boundaries().count(w[k]) > 0;
    if (crosses) continue;
    if (auto id = read_object_name(join(w, from, stop), false)) return id;
  }
  return std::nullopt;
}

// The display name of an object id, for building plan and observation text to read back.
std::string display(const std::string& id) { return display_name(id); }

// The last object named before i (the antecedent of "it"), other than `except` ("removed it
// from the pan": not the pan).
std::optional<std::string> antecedent(const Words& w, size_t i, const std::string& except = "") {
  for (size_t j = i; j-- > 0;) {
    auto id = object_after(w, j);
    if (id && *id != except) return id;
  }
  return std::nullopt;
}

// A verb's forms and the plan text they map to.
struct Verb {
  Words forms;
  const char* plan;
  bool particle;  // "on"/"off" may follow the object ("turn the stove on")
};

// The verb whose forms hold `word` (the last in the table when several do), or null.
const Verb* verb_of(const std::string& word) {
  static const std::vector<Verb> kVerbs = {
      {{"toggled", "toggle", "toggling", "toggles", "turned", "turn", "turning", "turns",
        "switched", "switch", "switching"},
       "toggle",
       true},
      {{"opened", "open", "opening", "opens"}, "open", false},
      {{"closed", "close", "closing", "closes"}, "close", false},
      {{"picked", "pick", "picking", "picks"}, "pick up", false},
      {{"grabbed", "grab", "grabbing", "grasped", "grasp", "grasping", "retrieved", "retrieve",
        "retrieving", "removed", "remove", "removing"},
       "pick up",
       false},
      {{"put", "putting", "puts", "placed", "place", "placing", "places"}, "put", false},
      {{"poured", "pour", "pouring", "pours"}, "pour", false},
      {{"sliced", "slice", "slicing", "slices", "cut", "cutting"}, "slice", false},
      {{"cracked", "crack", "cracking", "cracks"}, "crack", false},
      {{"moved", "move", "moving", "moves", "navigated", "navigate", "navigating", "went", "go",
        "going"},
       "move",
       false},
  };
  const Verb* verb = nullptr;
  for (const auto& v : kVerbs) {
    if (std::find(v.forms.begin(), v.forms.end(), word) != v.forms.end()) verb = &v;
  }
  return verb;
}

// "turn the stove burner on", "toggle it off": a toggle whose particle follows its object,
// within five words of j (the verb at i); `head` is the verb's plan text.
std::optional<Action> toggle_with_particle_after(
    const Words& w, size_t i, size_t j, std::string head, size_t* end) {
  for (size_t k = j; k < w.size() && k < j + 5; ++k) {
    if (w[k] == "on" || w[k] == "off") {
      head += " " + w[k];
      Words rest(w.begin() + j, w.begin() + k);
      auto obj = rest.size() == 1 && rest[0] == "it" ? antecedent(w, i) : object_after(rest, 0);
      if (!obj) return std::nullopt;
      auto a = parse_plan_text(head + " " + display(*obj));
      if (a && end) *end = k + 1;
      return a;
    }
    if (boundaries().count(w[k])) break;
  }
  return std::nullopt;
}

// The words after a verb phrase's head (from j, the verb at i), normalised: articles dropped,
// "it" as its antecedent, "inside"/"into" as "in" (but "into" kept for a pour), "on top
// of"/"onto" as "on", "water from" as "liquid from". `source` receives the index in w of each
// normalised word's last source word.
Words normalised_object_words(
    const Words& w, size_t i, size_t j, const std::string& head, std::vector<size_t>* source) {
  Words norm;
  for (size_t k = j; k < w.size() && k < j + 12; ++k) {
    const std::string& t = w[k];
    if (t == "," || t == "." || t == ";" || t == "because" || t == "as" || t == "but" ||
        t == "before" || t == "after" || t == "instead" || t == "and" || t == "so" ||
        t == "while" || t == "when") {
      break;
    }
    if (is_article(t)) continue;
    if (t == "it" || t == "them") {
      std::optional<std::string> from;
      if (k + 1 < w.size() && (w[k + 1] == "from" || w[k + 1] == "off"))
        from = object_after(w, k + 2);
      auto a = antecedent(w, i, from.value_or(""));
      if (!a) break;
      norm.push_back(display(*a));
    } else if (head == "pour" && (t == "water" || t == "coffee" || t == "wine" || t == "liquid") &&
               k + 1 < w.size() && w[k + 1] == "from") {
      norm.push_back("liquid");
    } else if (t == "inside" || (t == "into" && head != "pour")) {
      norm.push_back("in");
    } else if (t == "onto") {
      norm.push_back("on");
    } else if (t == "on" && k + 2 < w.size() && w[k + 1] == "top" && w[k + 2] == "of") {
      norm.push_back("on");
      k += 2;
    } else {
      norm.push_back(t);
    }
    source->push_back(k);
  }
  return norm;
}

// A verb phrase starting at i read as a plan action: the verb's tense or gerund mapped to plan
// text ("toggled on the toaster" → "toggle on toaster", "putting the bread slice inside the
// toaster" → "put bread slice in toaster", "toggle it on" → "toggle on <antecedent>"), then the
// longest prefix that parse_plan_text reads.
std::optional<Action> action_at(const Words& w, size_t i, size_t* end = nullptr) {
  if (i >= w.size()) return std::nullopt;
  const Verb* verb = verb_of(w[i]);
  if (!verb) return std::nullopt;
  size_t j = i + 1;
  std::string head = verb->plan;
  if (head == "pick up" && j < w.size() && w[j] == "up") ++j;
  if (head == "move" && j < w.size() && (w[j] == "to" || w[j] == "towards")) ++j;
  if (head == "move") head = "move to";
  if (verb->particle) {
    if (j < w.size() && (w[j] == "on" || w[j] == "off")) {
      head += " " + w[j++];
    } else {
      return toggle_with_particle_after(w, i, j, head, end);
    }
  }
  std::vector<size_t> source;
  const Words norm = normalised_object_words(w, i, j, head, &source);
  for (size_t n = norm.size(); n >= 1; --n) {
    std::string text = head + " " + join(norm, 0, n);
    if (auto a = parse_plan_text(text)) {
      if (end) *end = source[n - 1] + 1;
      return a;
    }
  }
  return std::nullopt;
}

// The nearest verb phrase that ends just before i ("toggled on the toaster before ..."): the
// closest verb within ten words whose action reading ends at i.
std::optional<Action> action_before(const Words& w, size_t i) {
  for (size_t back = 1; back <= 10 && back <= i; ++back) {
    size_t end = 0;
    auto a = action_at(w, i - back, &end);
    if (a && end == i) return a;
  }
  return std::nullopt;
}

// State words as observation sentences write them ("mug (filled with water and clean)").
std::optional<std::string> state_at(const Words& w, size_t i, size_t* end) {
  static const std::vector<std::pair<Words, const char*>> kStates = {
      {{"filled", "with", "water"}, "filled with water"},
      {{"filled", "with", "coffee"}, "filled with coffee"},
      {{"filled", "with", "wine"}, "filled with wine"},
      {{"full", "of", "water"}, "filled with water"},
      {{"turned", "on"}, "turned on"},
      {{"turned", "off"}, "turned off"},
      {{"switched", "on"}, "turned on"},
      {{"switched", "off"}, "turned off"},
      {{"dirty"}, "dirty"},
      {{"clean"}, "clean"},
      {{"empty"}, "empty"},
      {{"open"}, "open"},
      {{"opened"}, "open"},
      {{"closed"}, "closed"},
      {{"sliced"}, "sliced"},
      {{"cooked"}, "cooked"},
  };
  for (const auto& [phrase, word] : kStates) {
    if (at(w, i, phrase)) {
      *end = i + phrase.size();
      return std::string(word);
    }
  }
  return std::nullopt;
}

// The facts of one observation sentence built from a free-text clause ("mug (dirty)", "pot is
// on top of first stove burner"), as the observation reader reads them.
std::vector<Proposition> observed(const std::string& sentence) {
  std::vector<std::string> objects;
  auto r = read_observation_sentence(sentence, ReaderOptions{false}, &objects);
  return r ? *r.value : std::vector<Proposition>{};
}

bool is_copula(const std::string& t) {
  return t == "is" || t == "was" || t == "were" || t == "are" || t == "remained" ||
         t == "remains" || t == "being" || t == "been" || t == "be";
}

bool negated_before(const Words& w, size_t i) {
  for (size_t k = i; k-- > 0 && k + 3 >= i;) {
    if (w[k] == "not" || w[k] == "never" || w[k] == "n't" || w[k] == "no") return true;
  }
  return false;
}

struct Claims {
  std::vector<Proposition> list;
  std::set<std::string> kinds;
  void add(Proposition p, const char* kind) {
    if (std::find(list.begin(), list.end(), p) == list.end()) list.push_back(std::move(p));
    kinds.insert(kind);
  }
  void add_all(const std::vector<Proposition>& ps, const char* kind) {
    for (const auto& p : ps) add(p, kind);
  }
};

Proposition prop(Pred pred, std::vector<std::string> objects, std::vector<Action> actions = {}) {
  Proposition p;
  p.pred = pred;
  p.objects = std::move(objects);
  p.actions = std::move(actions);
  return p;
}

// A passive clause starting at its subject read as the action that made it ("the coffee
// machine was turned off" → toggle off coffee machine, "pot is put in the sink" → put pot in
// sink): the verb moved before its subject and read as an active phrase.
std::optional<Action> passive_action_at(const Words& w, size_t i) {
  size_t end = 0;
  auto obj = object_after(w, i, &end);
  if (!obj || end + 1 >= w.size() || !is_copula(w[end])) return std::nullopt;
  Words active = {w[end + 1], display(*obj)};
  active.insert(active.end(), w.begin() + end + 2, w.end());
  return action_at(active, 0);
}

// A passive clause that ends just before i ("faucet is turned on and off before ..."): the
// nearest copula within eight words with an object before it.
std::optional<Action> passive_action_before(const Words& w, size_t i, size_t* start) {
  for (size_t back = 1; back <= 8 && back <= i; ++back) {
    const size_t c = i - back;
    if (!is_copula(w[c]) || c == 0) continue;
    for (size_t n = 1; n <= 4 && n <= c; ++n) {
      size_t end = 0;
      auto obj = object_after(w, c - n, &end);
      if (!obj || end != c) continue;
      Words active = {w.begin() + c + 1, w.begin() + i};
      if (active.empty()) return std::nullopt;
      active.insert(active.begin() + 1, display(*obj));
      if (auto a = action_at(active, 0)) {
        *start = c - n;
        return a;
      }
    }
    return std::nullopt;
  }
  return std::nullopt;
}

// The failed actions of a sentence. "failed to A" / "unable to A" states the failure: a
// failed(A) claim. "could not A" / "cannot be put ..." states a consequence ("as a result, the
// plate cannot be put inside the microwave"): no claim of its own, but the step a missing
// step was needed for. Returns the first of either kind, the step that needed a missing one.
std::optional<Action> read_failures(const Words& w, Claims* claims) {
  std::optional<Action> needed;
  for (size_t i = 0; i < w.size(); ++i) {
    size_t from = 0;
    bool stated = false;
    if (at(w, i, {"failed", "to"}) || at(w, i, {"fails", "to"}) || at(w, i, {"unable", "to"})) {
      from = i + 2;
      stated = true;
    } else if (at(w, i, {"could", "not"}) || at(w, i, {"can", "not"})) {
      from = i + 2;
    } else if (w[i] == "cannot" || w[i] == "couldn't" || w[i] == "can't") {
      from = i + 1;
    } else {
      continue;
    }
    std::optional<Action> a;
    if (from + 1 < w.size() && w[from] == "be") {
      // Passive: "the plate cannot be put inside the microwave".
      if (auto subject = object_before(w, i)) {
        Words active = {w.begin() + from + 1, w.end()};
        active.insert(active.begin() + 1, display(*subject));
        a = action_at(active, 0);
      }
    } else {
      a = action_at(w, from);
    }
    if (!a) continue;
    if (stated) claims->add(prop(Pred::kFailed, {}, {*a}), "failed");
    if (!needed) needed = a;
  }
  return needed;
}

// before(A, B) / missing_before(A, B): "A before (trying to) B", "B after A" (either may be
// passive: "faucet is turned on and off before pot is put in the sink"); "should have A before
// B" and "did not / never A before B" say A was missing before B. Returns the word spans the
// two actions took: what they describe is the order of steps, not the scene (no state or
// location claims are read there).
std::vector<std::pair<size_t, size_t>> read_order(const Words& w, Claims* claims) {
  std::vector<std::pair<size_t, size_t>> spans;
  for (size_t i = 0; i < w.size(); ++i) {
    if (w[i] != "before" && w[i] != "after") continue;
    size_t k = i + 1;
    while (k < w.size() && (w[k] == "trying" || w[k] == "attempting" || w[k] == "to" ||
                            w[k] == "tried" || w[k] == "attempted" ||
                            (w[k] == "it" && k + 1 < w.size() &&
                             (w[k + 1] == "tried" || w[k + 1] == "attempted")))) {
      ++k;
    }
    auto second = action_at(w, k);
    if (!second) second = passive_action_at(w, k);
    if (!second) continue;
    size_t start = i;
    auto first = action_before(w, i);
    if (first) {
      for (size_t back = 1; back <= 10 && back <= i; ++back) {
        size_t end = 0;
        if (action_at(w, i - back, &end) && end == i) {
          start = i - back;
          break;
        }
      }
    } else {
      first = passive_action_before(w, i, &start);
    }
    if (!first) continue;
    size_t stop = k;
    while (stop < w.size() && !boundaries().count(w[stop])) ++stop;
    spans.emplace_back(start, stop);
    bool should = false, denied = false;
    for (size_t b = start; b-- > 0 && b + 6 > start;) {
      if (at(w, b, {"should", "have"}) || w[b] == "forgot" || at(w, b, {"needs", "to"}) ||
          at(w, b, {"needed", "to"}) || w[b] == "must") {
        should = true;
      }
      if (w[b] == "never" || at(w, b, {"did", "not"}) || w[b] == "didn't" || w[b] == "without") {
        denied = true;
      }
      if (w[b] == ",") break;
    }
    if (w[i] == "after") {
      claims->add(prop(Pred::kBefore, {}, {*second, *first}), "order");
    } else if (should || denied) {
      claims->add(prop(Pred::kMissingBefore, {}, {*first, *second}), "missing");
    } else {
      claims->add(prop(Pred::kBefore, {}, {*first, *second}), "order");
    }
  }
  return spans;
}

using Spans = std::vector<std::pair<size_t, size_t>>;

bool in_spans(const Spans& spans, size_t i) {
  for (const auto& [a, b] : spans) {
    if (i >= a && i < b) return true;
  }
  return false;
}

// holding(X) at word i: "mis-identified X as Y", "picked up X instead", "instead picked up X",
// "X was still inside the robot gripper".
void read_holding_at(const Words& w, size_t i, Claims* claims) {
  if (w[i] == "mis-identified" || w[i] == "misidentified" || w[i] == "mistook") {
    if (auto x = object_after(w, i + 1)) claims->add(prop(Pred::kHolding, {*x}), "holding");
  }
  if (at(w, i, {"picked", "up"}) || at(w, i, {"grabbed"}) || at(w, i, {"grasped"})) {
    size_t start = i + (w[i] == "picked" ? 2 : 1), end = 0;
    auto x = object_after(w, start, &end);
    bool instead = (i > 0 && w[i - 1] == "instead") || (end < w.size() && w[end] == "instead");
    if (x && instead) claims->add(prop(Pred::kHolding, {*x}), "holding");
  }
  if ((at(w, i, {"still", "inside"}) || at(w, i, {"still", "in"})) && i > 0 &&
      is_copula(w[i - 1])) {
    size_t k = i + 2;
    while (k < w.size() && is_article(w[k])) ++k;
    if (k < w.size() && w[k] == "robot") {
      if (auto x = object_before(w, i - 1)) claims->add(prop(Pred::kHolding, {*x}), "holding");
    }
  }
}

// dropped(X) at word i: "X was dropped", "dropped X", "X fell", "X slipped" (not negated).
void read_dropped_at(const Words& w, size_t i, Claims* claims) {
  if (w[i] == "dropped" && !negated_before(w, i)) {
    if (i > 0 && is_copula(w[i - 1])) {
      if (auto x = object_before(w, i - 1)) claims->add(prop(Pred::kDropped, {*x}), "dropped");
    } else if (auto x = object_after(w, i + 1)) {
      claims->add(prop(Pred::kDropped, {*x}), "dropped");
    }
  }
  if ((w[i] == "fell" || w[i] == "slipped") && !negated_before(w, i)) {
    if (auto x = object_before(w, i)) claims->add(prop(Pred::kDropped, {*x}), "dropped");
  }
}

// state(X, word) after the copula at i, its state words from k: "X is/was (already|still)
// STATE".
void read_state_after_copula(const Words& w, size_t i, size_t k, Claims* claims) {
  size_t end = 0;
  auto state = state_at(w, k, &end);
  if (state && (end >= w.size() || boundaries().count(w[end]) || w[end] == "at" || w[end] == "by" ||
                w[end] == "in" || w[end] == "when")) {
    if (auto x = object_before(w, i)) {
      claims->add_all(observed(display(*x) + " (" + *state + ")"), "state");
    }
  }
}

// on_top / inside after the copula at i, from k: "X was (placed|put|left) on top of Y", "X is
// inside Y", "X ended up on top of Y". "In" a receptacle that holds on top is on top of it
// ("the apple is in the plate"), as observation sentences write it.
void read_location_after_copula(const Words& w, size_t i, size_t k, Claims* claims) {
  size_t r = k;
  while (r < w.size() && (w[r] == "placed" || w[r] == "put" || w[r] == "left" ||
                          w[r] == "located" || w[r] == "sitting" || w[r] == "lying")) {
    ++r;
  }
  const bool on = at(w, r, {"on", "top", "of"}) || (r < w.size() && w[r] == "on");
  const bool in = r < w.size() && (w[r] == "inside" || w[r] == "in" || w[r] == "into");
  if (!(on || in) || (i > 0 && w[i - 1] == "it")) return;
  size_t y_at = r + (at(w, r, {"on", "top", "of"}) ? 3 : 1);
  auto y = object_after(w, y_at);
  auto x = object_before(w, i);
  size_t g = y_at;
  while (g < w.size() && is_article(w[g])) ++g;
  bool gripper = g < w.size() && w[g] == "robot";
  if (x && gripper) {
    claims->add(prop(Pred::kHolding, {*x}), "holding");
  } else if (x && y && *x != *y) {
    const ObjectType* yt = type_of_id(*y);
    bool inside = in && !(yt && yt->holds == Holds::kOnTop);
    claims->add_all(
        observed(display(*x) + (inside ? " is inside " : " is on top of ") + display(*y)),
        "location");
  }
}

// A state or location after a copula (or "ended up") at word i, not negated.
void read_copula_at(const Words& w, size_t i, Claims* claims) {
  const bool ended_up = at(w, i, {"ended", "up"});
  if (!(is_copula(w[i]) || ended_up) || negated_before(w, i + 1)) return;
  size_t k = i + (ended_up ? 2 : 1);
  while (k < w.size() && (w[k] == "already" || w[k] == "still" || w[k] == "left")) ++k;
  read_state_after_copula(w, i, k, claims);
  read_location_after_copula(w, i, k, claims);
}

// "an empty X", "the dirty X": a state before its object.
void read_article_state_at(const Words& w, size_t i, Claims* claims) {
  if ((w[i] == "empty" || w[i] == "dirty") && i > 0 && is_article(w[i - 1])) {
    if (auto x = object_after(w, i + 1)) {
      claims->add_all(observed(display(*x) + " (" + w[i] + ")"), "state");
    }
  }
}

// "there was already a pot on it": a location.
void read_there_is_at(const Words& w, size_t i, Claims* claims) {
  if (!at(w, i, {"there", "was"}) && !at(w, i, {"there", "is"})) return;
  size_t k = i + 2;
  while (k < w.size() && (w[k] == "already" || w[k] == "still")) ++k;
  size_t end = 0;
  auto x = object_after(w, k, &end);
  if (!x || end >= w.size() || (w[end] != "on" && w[end] != "in" && w[end] != "inside")) return;
  size_t y_at = end + (at(w, end, {"on", "top", "of"}) ? 3 : 1);
  auto y = y_at < w.size() && w[y_at] == "it" ? antecedent(w, i) : object_after(w, y_at);
  if (y && *x != *y) {
    const ObjectType* yt = type_of_id(*y);
    bool inside = yt && yt->holds == Holds::kInside;
    claims->add_all(
        observed(display(*x) + (inside ? " is inside " : " is on top of ") + display(*y)),
        "location");
  }
}

// missing_before(D, failing step) at word i: "never D", "did not D", "without D-ing", "forgot
// to D"; the failing step is the sentence's failed action where it read one other than D.
void read_missing_at(const Words& w,
                     size_t i,
                     const std::optional<Action>& failed,
                     const Spans& spans,
                     Claims* claims) {
  size_t d_at = 0;
  if (w[i] == "never" || w[i] == "without") {
    d_at = i + 1;
  } else if (at(w, i, {"did", "not"}) || at(w, i, {"forgot", "to"})) {
    d_at = i + 2;
  } else if (w[i] == "didn't") {
    d_at = i + 1;
  }
  if (!d_at || in_spans(spans, d_at)) return;
  size_t end = 0;
  auto d = action_at(w, d_at, &end);
  if (d && d->kind != ActionKind::kNavigate) {
    Action f = failed && *failed != *d ? *failed : Action{ActionKind::kNavigate, kFailingStep, ""};
    claims->add(prop(Pred::kMissingBefore, {}, {*d, f}), "missing");
  }
}

// The claims of one sentence: its failures and orderings, then at each word the cues above
// (no state or location read inside an ordering's span: it describes steps, not the scene).
void read_sentence(const Words& w, Claims* claims) {
  const std::optional<Action> failed = read_failures(w, claims);
  const Spans spans = read_order(w, claims);
  for (size_t i = 0; i < w.size(); ++i) {
    read_holding_at(w, i, claims);
    read_dropped_at(w, i, claims);
    if (in_spans(spans, i)) continue;
    read_copula_at(w, i, claims);
    read_article_state_at(w, i, claims);
    read_there_is_at(w, i, claims);
    read_missing_at(w, i, failed, spans, claims);
  }
}

}  // namespace

Reading<ExplanationReading> read_free_text_explanation(const std::string& text) {
  Words words = tokenize(text);
  Claims claims;
  Words sentence;
  for (size_t i = 0; i <= words.size(); ++i) {
    if (i == words.size() || words[i] == "." || words[i] == ";") {
      if (!sentence.empty()) read_sentence(sentence, &claims);
      sentence.clear();
    } else {
      sentence.push_back(words[i]);
    }
  }
  if (claims.list.empty()) {
    return {std::nullopt, "no free-text cue reads in \"" + text_match::squeeze(text) + "\""};
  }
  std::string form = "free text:";
  bool first = true;
  for (const auto& k : claims.kinds) {
    form += (first ? " " : ", ") + k;
    first = false;
  }
  return {ExplanationReading{claims.list, form}, ""};
}

}  // namespace cohex::rules
