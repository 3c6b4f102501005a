// read_explanation (text_reader.h): the cause clauses of every failure family, in cohex's
// phrasings (explanations.cpp, seven per family) and the authors' CounterFactual templates,
// behind the lead-ins of both.

#include <set>

#include "rules/text_reader.h"
#include "rules/text_reader_match.h"

namespace cohex::rules {

namespace {

using text_match::Bound;
using text_match::Slots;

// One cause clause: its template, the predicate it asserts and the slots that fill the
// predicate's arguments, in order.
struct ClauseForm {
  const char* pattern;
  Pred pred;
  std::vector<const char*> args;
};

const std::vector<ClauseForm>& clause_forms() {
  static const std::vector<ClauseForm> kForms = {
      // Wrong order: before(P, Q), "P was done before Q".
      // Authors: "The robot fails because it turn on second stove burner before doing - put pot
      // on fourth stove burner"; "Wrong plan - put mug in coffee machine after turn on coffee
      // machine" (Q after P).
      {"it {a:p} before doing - {a:q}", Pred::kBefore, {"p", "q"}},
      {"{a:q} after {a:p}", Pred::kBefore, {"p", "q"}},
      // cohex (explanations.cpp, kWrongOrder).
      {"it tried to {a:p} before it had done {a:q}", Pred::kBefore, {"p", "q"}},
      {"the robot did {a:p} before {a:q}", Pred::kBefore, {"p", "q"}},
      {"{a:q} should have come before {a:p}, not after it", Pred::kBefore, {"p", "q"}},
      {"{g:p} came before {g:q} in its plan", Pred::kBefore, {"p", "q"}},
      {"the steps were in the wrong order: {a:p} was done before {a:q}", Pred::kBefore, {"p", "q"}},
      {"it performed {a:p} ahead of {a:q}", Pred::kBefore, {"p", "q"}},
      {"the plan has {a:p} too early, before {a:q}", Pred::kBefore, {"p", "q"}},
      // Dropped: dropped(X). Authors' four, then cohex's (one is shared).
      {"robot failed to keep {o:x} in the gripper while moving to {o:y}", Pred::kDropped, {"x"}},
      {"it dropped {o:x} while moving to {o:y}", Pred::kDropped, {"x"}},
      {"{o:x} was dropped by the robot", Pred::kDropped, {"x"}},
      {"dropped {o:x} while moving", Pred::kDropped, {"x"}},
      {"the robot dropped {o:x} on its way to {o:y}", Pred::kDropped, {"x"}},
      {"the robot could not keep {o:x} in its gripper while moving to {o:y}",
       Pred::kDropped,
       {"x"}},
      {"{o:x} slipped out of the robot's gripper during the move to {o:y}", Pred::kDropped, {"x"}},
      {"{o:x} fell from the gripper while the robot was moving", Pred::kDropped, {"x"}},
      {"the robot lost its grip on {o:x} before reaching {o:y}", Pred::kDropped, {"x"}},
      // Blocking: blocking(B, T). The first two are the authors' and cohex's.
      {"{o:b} is blocking {o:t}", Pred::kBlocking, {"b", "t"}},
      {"{o:t} is being blocked by {o:b}", Pred::kBlocking, {"b", "t"}},
      {"{o:b} was in the way of {o:t}", Pred::kBlocking, {"b", "t"}},
      {"{o:b} blocked {o:t}, so the robot could not grasp it", Pred::kBlocking, {"b", "t"}},
      {"{o:t} could not be picked up while {o:b} was blocking it", Pred::kBlocking, {"b", "t"}},
      {"it failed to perform {t:a}, with {o:b} blocking {o:t}", Pred::kBlocking, {"b", "t"}},
      {"the robot's grasp of {o:t} was blocked by {o:b}", Pred::kBlocking, {"b", "t"}},
      // Occupied receptacle (cohex's blocking family): occupied(R, O).
      {"{o:r} is occupied by {o:o}", Pred::kOccupied, {"r", "o"}},
      {"{o:o} was already occupying {o:r}", Pred::kOccupied, {"r", "o"}},
      {"there was no room for {o:x} in {o:r} because of {o:o}", Pred::kOccupied, {"r", "o"}},
      {"there was no room for {o:x} on {o:r} because of {o:o}", Pred::kOccupied, {"r", "o"}},
      {"{o:r} was full: {o:o} occupied it", Pred::kOccupied, {"r", "o"}},
      {"the robot could not put {o:x} in {o:r} since {o:o} was there", Pred::kOccupied, {"r", "o"}},
      {"the robot could not put {o:x} on {o:r} since {o:o} was there", Pred::kOccupied, {"r", "o"}},
      {"{o:o} took up {o:r} when the robot tried to {a:a}", Pred::kOccupied, {"r", "o"}},
      {"{o:o} was blocking {o:r}", Pred::kOccupied, {"r", "o"}},
      // Action failed: failed(A). Authors: "Failed to do (pick_up, Mug)", "... because it failed
      // to execute (pick_up, Pot)", "... because did not put_in pot" (the target left out).
      {"failed to do {t:a}", Pred::kFailed, {"a"}},
      {"it failed to execute {t:a}", Pred::kFailed, {"a"}},
      {"did not {k:a}", Pred::kFailed, {"a"}},
      {"it did not manage to {a:a}", Pred::kFailed, {"a"}},
      {"executing {a:a} did not succeed", Pred::kFailed, {"a"}},
      {"the action {t:a} failed", Pred::kFailed, {"a"}},
      {"it was unable to perform {a:a} at {n:t}", Pred::kFailed, {"a"}},
      {"the robot could not {a:a}", Pred::kFailed, {"a"}},
      {"{a:a} failed at {n:t}", Pred::kFailed, {"a"}},
      // Missing step: missing_before(D, F), "D is missing before F".
      // The authors' "Robot failed to execute - pick up pot) because it did not do put pot on
      // fourth stove burner before executing it." fills its two slots the other way round:
      // every one of its 27 records names a pick-up as the failed action and the put that
      // needs it as the step not done, and their plan labels (missing_e: all E, missing_c:
      // all C) follow only when it is read as missing_before(pick up, put).
      {"robot failed to execute - {a:d}) because it did not do {a:f} before executing it",
       Pred::kMissingBefore,
       {"d", "f"}},
      {"the robot can't {a:f} without doing {a:d} before", Pred::kMissingBefore, {"d", "f"}},
      {"the step of {a:d} is missing before {a:f}", Pred::kMissingBefore, {"d", "f"}},
      {"there is no {a:d} action in the plan before {a:f}", Pred::kMissingBefore, {"d", "f"}},
      {"the step {a:d} is missing before {a:f}", Pred::kMissingBefore, {"d", "f"}},
      {"it cannot {a:f} without doing {a:d} first", Pred::kMissingBefore, {"d", "f"}},
      {"the plan skipped {a:d}, which is needed before {a:f}", Pred::kMissingBefore, {"d", "f"}},
      {"it forgot to {a:d} before trying to {a:f}", Pred::kMissingBefore, {"d", "f"}},
      {"the robot should {a:d} before it can {a:f}", Pred::kMissingBefore, {"d", "f"}},
      {"the plan lacks {a:d} ahead of {a:f}", Pred::kMissingBefore, {"d", "f"}},
  };
  return kForms;
}

// Lead-ins around a cause clause {c:c}. They state that the task (or an action) failed, which
// every explanation presupposes; the clause alone carries the claim. cohex's six
// (explanations.cpp: lead) and the authors' ("The robot failed to perform (pick_up, Pot)
// because", "Robot could not pick up pot because", "The robot fails because", "Wrong plan -").
const char* const kLeads[] = {
    "{c:c}",
    "the robot failed to {x:x} because {c:c}",
    "the robot could not {x:x}: {c:c}",
    "failure: {c:c}",
    "{x:x} failed because {c:c}",
    "the robot fails because {c:c}",
    "robot could not {x:x} because {c:c}",
    "wrong plan - {c:c}",
};

struct ClauseReading {
  std::vector<Proposition> claims;
  std::string form;
};

std::vector<ClauseReading> read_clause(const std::string& clause) {
  std::vector<ClauseReading> out;
  for (const auto& form : clause_forms()) {
    for (const auto& bound : text_match::match(form.pattern, clause)) {
      Slots slots;
      bool ok = true;
      for (const auto& b : bound) ok = ok && text_match::parse_slot(b, ReaderOptions{}, &slots);
      if (!ok) continue;
      Proposition p;
      p.pred = form.pred;
      for (const char* name : form.args) {
        auto a = slots.actions.find(name);
        if (a != slots.actions.end()) {
          p.actions.push_back(a->second);
        } else {
          p.objects.push_back(slots.objects[name]);
        }
      }
      out.push_back({{p}, form.pattern});
    }
  }
  return out;
}

std::string claims_key(const std::vector<Proposition>& claims) {
  std::string s;
  for (const auto& c : claims) s += (s.empty() ? "" : " ") + c.to_string();
  return s;
}

}  // namespace

Reading<ExplanationReading> read_explanation(const std::string& raw) {
  const std::string text = text_match::strip_final_periods(text_match::squeeze(raw));
  if (text.empty()) return {std::nullopt, "the explanation is empty"};
  std::vector<ClauseReading> readings;
  for (const char* lead : kLeads) {
    for (const auto& bound : text_match::match(lead, text)) {
      for (const auto& b : bound) {
        if (b.type != 'c') continue;
        for (auto& r : read_clause(text_match::strip_final_periods(b.raw))) {
          readings.push_back(std::move(r));
        }
      }
    }
  }
  if (readings.empty()) {
    return {std::nullopt, "no explanation template matches \"" + text + "\""};
  }
  std::set<std::string> distinct;
  for (const auto& r : readings) distinct.insert(claims_key(r.claims));
  if (distinct.size() > 1) {
    std::string all;
    for (const auto& d : distinct) all += (all.empty() ? "" : " or ") + d;
    return {std::nullopt, "the explanation reads two ways: " + all};
  }
  return {ExplanationReading{readings[0].claims, readings[0].form}, ""};
}

}  // namespace cohex::rules
