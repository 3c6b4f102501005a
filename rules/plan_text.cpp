#include "rules/plan_text.h"

#include <algorithm>
#include <cctype>

#include "rules/world.h"

namespace cohex::rules {

namespace {

const char* const kOrdinalWords[] = {"first", "second",  "third",  "fourth", "fifth",
                                     "sixth", "seventh", "eighth", "ninth",  "tenth"};

std::string lower_squeezed(const std::string& s) {
  std::string out;
  for (char c : s) {
    char l = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (std::isspace(static_cast<unsigned char>(l))) {
      if (!out.empty() && out.back() != ' ') out += ' ';
    } else {
      out += l;
    }
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == '.')) out.pop_back();
  return out;
}

bool starts_with(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

// Splits "a SEP b" at the first SEP; false when absent.
bool split_at(const std::string& s, const std::string& sep, std::string* a, std::string* b) {
  auto pos = s.find(sep);
  if (pos == std::string::npos) return false;
  *a = s.substr(0, pos);
  *b = s.substr(pos + sep.size());
  return !a->empty() && !b->empty();
}

std::optional<std::string> state_word_of(const std::string& phrase) {
  static const char* const kWords[] = {"open",         "closed",        "on",         "off",
                                       "filled_water", "filled_coffee", "empty",      "clean",
                                       "dirty",        "sliced",        "not_sliced", "cracked",
                                       "not_cracked",  "cooked",        "not_cooked"};
  for (const char* w : kWords) {
    if (phrase == state_phrase(w)) return std::string(w);
  }
  return std::nullopt;
}

Proposition fact(Pred pred, std::vector<std::string> objects) {
  Proposition p;
  p.pred = pred;
  p.objects = std::move(objects);
  return p;
}

}  // namespace

std::string id_from_display(const std::string& raw) {
  std::string name = lower_squeezed(raw);
  if (name.empty()) return "";
  if (name == "robot gripper") return kGripperId;
  int ordinal = 0;
  for (int i = 0; i < 10; ++i) {
    std::string w = std::string(kOrdinalWords[i]) + " ";
    if (starts_with(name, w)) {
      ordinal = i + 1;
      name = name.substr(w.size());
      break;
    }
  }
  std::string type;
  for (const auto& t : object_types()) {
    if (t.display == name) type = t.name;
  }
  if (type.empty()) {
    bool up = true;
    for (char c : name) {
      if (c == ' ') {
        up = true;
        continue;
      }
      type += up ? static_cast<char>(std::toupper(static_cast<unsigned char>(c))) : c;
      up = false;
    }
  }
  return ordinal ? type + "-" + std::to_string(ordinal) : type;
}

std::optional<Action> parse_plan_text(const std::string& raw) {
  std::string s = lower_squeezed(raw);
  auto known = [](const std::string& name, std::string* id) {
    *id = id_from_display(name);
    return !id->empty() && type_of_id(*id) != nullptr;
  };
  Action a;
  std::string x, y;
  auto one = [&](const std::string& prefix, ActionKind kind) {
    if (!starts_with(s, prefix) || !known(s.substr(prefix.size()), &x)) return false;
    a.kind = kind;
    a.object = x;
    return true;
  };
  if (one("move to ", ActionKind::kNavigate) || one("pick up ", ActionKind::kPickUp) ||
      one("toggle on ", ActionKind::kToggleOn) || one("turn on ", ActionKind::kToggleOn) ||
      one("toggle off ", ActionKind::kToggleOff) || one("turn off ", ActionKind::kToggleOff) ||
      one("open ", ActionKind::kOpen) || one("close ", ActionKind::kClose) ||
      one("slice ", ActionKind::kSlice) || one("crack ", ActionKind::kCrack)) {
    return a;
  }
  if (starts_with(s, "put ")) {
    std::string rest = s.substr(4), obj, dst;
    auto on = rest.find(" on "), in = rest.find(" in ");
    bool use_on = on != std::string::npos && (in == std::string::npos || on < in);
    if (!split_at(rest, use_on ? " on " : " in ", &obj, &dst)) return std::nullopt;
    if (!known(obj, &x) || !known(dst, &y)) return std::nullopt;
    a.kind = use_on ? ActionKind::kPutOn : ActionKind::kPutIn;
    a.object = x;
    a.target = y;
    return a;
  }
  if (starts_with(s, "pour ")) {
    std::string rest = s.substr(5), obj, dst;
    if (starts_with(rest, "liquid from ")) rest = rest.substr(12);
    if (!split_at(rest, " into ", &obj, &dst) || !known(obj, &x) || !known(dst, &y)) {
      return std::nullopt;
    }
    a.kind = ActionKind::kPour;
    a.object = x;
    a.target = y;
    return a;
  }
  return std::nullopt;
}

std::optional<ObservationItem> parse_observation_sentence(const std::string& raw) {
  std::string s = lower_squeezed(raw);
  ObservationItem item;
  item.sentence = raw;
  if (s == "nothing is inside robot gripper") {
    item.facts = {fact(Pred::kGripperEmpty, {})};
    return item;
  }
  const std::string held = " is inside robot gripper";
  if (s.size() > held.size() && s.compare(s.size() - held.size(), held.size(), held) == 0) {
    item.facts = {fact(Pred::kHolding, {id_from_display(s.substr(0, s.size() - held.size()))})};
    return item;
  }
  std::string a, b;
  if (s.back() == ')') {
    auto open = s.find(" (");
    if (open == std::string::npos) return std::nullopt;
    std::string id = id_from_display(s.substr(0, open));
    std::string inner = s.substr(open + 2, s.size() - open - 3);
    std::vector<std::string> phrases;
    std::string cur;
    for (size_t i = 0; i <= inner.size(); ++i) {
      if (i == inner.size() || inner.compare(i, 5, " and ") == 0 || inner[i] == ',') {
        std::string p = lower_squeezed(cur);
        if (!p.empty()) phrases.push_back(p);
        cur.clear();
        if (i < inner.size() && inner[i] != ',') i += 4;
        continue;
      }
      cur += inner[i];
    }
    for (const auto& p : phrases) {
      auto w = state_word_of(p);
      if (!w) return std::nullopt;
      item.facts.push_back(fact(Pred::kState, {id, *w}));
    }
    if (item.facts.empty()) return std::nullopt;
    return item;
  }
  struct Pattern {
    const char* sep;
    Pred pred;
    bool swap;
  };
  static const Pattern kPatterns[] = {{" is inside ", Pred::kInside, false},
                                      {" is on top of ", Pred::kOnTop, false},
                                      {" is below ", Pred::kOnTop, true},
                                      {" is on the left of ", Pred::kLeftOf, false},
                                      {" is on the right of ", Pred::kLeftOf, true},
                                      {" is beside ", Pred::kBeside, false},
                                      {" on the left of ", Pred::kLeftOf, false},
                                      {" on the right of ", Pred::kLeftOf, true},
                                      {" beside ", Pred::kBeside, false}};
  for (const auto& p : kPatterns) {
    if (!split_at(s, p.sep, &a, &b)) continue;
    std::string x = id_from_display(a), y = id_from_display(b);
    if (p.swap) std::swap(x, y);
    item.facts = {fact(p.pred, {x, y})};
    return item;
  }
  return std::nullopt;
}

}  // namespace cohex::rules
