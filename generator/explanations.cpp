// Explanation phrasings, declared in failures.h. An explanation is a lead-in
// ("The robot failed to boil water because ...") around a cause clause ("it dropped pot while
// moving to sink"), several of each per family, in the register of the authors' CounterFactual
// explanations and REFLECT's failure reasons. One lead-in with one action-failed clause is the
// paper's refinement template "The robot failed to complete [TASK] because it was unable to
// perform [ACTION] at [TIME]".

#include <cctype>

#include "generator/failures.h"

namespace cohex::generator {

using rules::action_name;
using rules::display_name;
using rules::format_clock;
using rules::gerund_text;
using rules::Holds;
using rules::ObjectType;
using rules::plan_text;
using rules::Pred;
using rules::to_thor;
using rules::type_of_id;

namespace {

constexpr int kLeads = 6;
constexpr int kClauses = 7;

std::string cap(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

std::string lead(int k, const std::string& task, const std::string& clause) {
  switch (k) {
    case 0:
      return cap(clause) + ".";
    case 1:
      return "The robot failed to " + task + " because " + clause + ".";
    case 2:
      return "The robot could not " + task + ": " + clause;
    case 3:
      return "Failure: " + clause + ".";
    case 4:
      return cap(task) + " failed because " + clause;
    default:
      return "The robot failed to complete " + task + " because " + clause;
  }
}

// wrong order: "it tried to %p before it had done %q", the claim's two written steps.
std::string wrong_order_clause(const Injection& inj, int k) {
  const std::string p = plan_text(inj.claim_written[0]);
  const std::string q = plan_text(inj.claim_written[1]);
  const std::string gp = gerund_text(inj.claim_written[0]);
  const std::string gq = gerund_text(inj.claim_written[1]);
  const char* const forms[kClauses] = {"it tried to %p before it had done %q",
                                       "the robot did %p before %q",
                                       "%q should have come before %p, not after it",
                                       "%gp came before %gq in its plan",
                                       "the steps were in the wrong order: %p was done before %q",
                                       "it performed %p ahead of %q",
                                       "the plan has %p too early, before %q"};
  std::string s = forms[k];
  auto sub = [&](const std::string& key, const std::string& value) {
    for (auto pos = s.find(key); pos != std::string::npos; pos = s.find(key, pos + value.size())) {
      s.replace(pos, key.size(), value);
    }
  };
  sub("%gp", gp);
  sub("%gq", gq);
  sub("%p", p);
  sub("%q", q);
  return s;
}

// dropped(X) while moving to Y.
std::string dropped_clause(const Injection& inj, const EpisodeStep& step, int k) {
  const Proposition& c = inj.claim;
  const std::string x = display_name(c.objects[0]);
  const std::string y = display_name(step.action.object);
  switch (k) {
    case 0:
      return "it dropped " + x + " while moving to " + y;
    case 1:
      return x + " was dropped by the robot";
    case 2:
      return "the robot dropped " + x + " on its way to " + y;
    case 3:
      return "the robot could not keep " + x + " in its gripper while moving to " + y;
    case 4:
      return x + " slipped out of the robot's gripper during the move to " + y;
    case 5:
      return x + " fell from the gripper while the robot was moving";
    default:
      return "the robot lost its grip on " + x + " before reaching " + y;
  }
}

// occupied(R, O) at a put of X into R.
std::string occupied_clause(const Injection& inj, const EpisodeStep& step, int k) {
  const Proposition& c = inj.claim;
  const std::string act = plan_text(step.action);
  const std::string r = display_name(c.objects[0]);
  const std::string o = display_name(c.objects[1]);
  const std::string x = display_name(step.action.object);
  const ObjectType* rt = type_of_id(c.objects[0]);
  const std::string prep = rt && rt->holds == Holds::kOnTop ? "on" : "in";
  switch (k) {
    case 0:
      return r + " is occupied by " + o;
    case 1:
      return o + " was already occupying " + r;
    case 2:
      return "there was no room for " + x + " " + prep + " " + r + " because of " + o;
    case 3:
      return r + " was full: " + o + " occupied it";
    case 4:
      return "the robot could not put " + x + " " + prep + " " + r + " since " + o + " was there";
    case 5:
      return o + " took up " + r + " when the robot tried to " + act;
    default:
      return o + " was blocking " + r;
  }
}

// blocking(B, T) at a pick-up of T.
std::string blocking_clause(const Injection& inj, const EpisodeStep& step, int k) {
  const Proposition& c = inj.claim;
  const std::string thor = to_thor(step.action);
  const std::string b = display_name(c.objects[0]);
  const std::string t = display_name(c.objects[1]);
  switch (k) {
    case 0:
      return b + " is blocking " + t;
    case 1:
      return t + " is being blocked by " + b;
    case 2:
      return b + " was in the way of " + t;
    case 3:
      return b + " blocked " + t + ", so the robot could not grasp it";
    case 4:
      return t + " could not be picked up while " + b + " was blocking it";
    case 5:
      return "it failed to perform " + thor + ", with " + b + " blocking " + t;
    default:
      return "the robot's grasp of " + t + " was blocked by " + b;
  }
}

// failed(A) of the explained step, at its clock time.
std::string action_failed_clause(const EpisodeStep& step, int k) {
  const std::string thor = to_thor(step.action);
  const std::string act = plan_text(step.action);
  const std::string time = format_clock(step.time_s);
  switch (k) {
    case 0:
      return "it failed to execute " + thor;
    case 1:
      return "it did not manage to " + act;
    case 2:
      return "executing " + act + " did not succeed";
    case 3:
      return "the action " + thor + " failed";
    case 4:
      return "it was unable to perform " + act + " at " + time;
    case 5:
      return "the robot could not " + act;
    default:
      return act + " failed at " + time;
  }
}

// missing_before(D, F), the claim's two written steps.
std::string missing_clause(const Injection& inj, int k) {
  const std::string d = plan_text(inj.claim_written[0]);
  const std::string f = plan_text(inj.claim_written[1]);
  switch (k) {
    case 0:
      return "the step " + d + " is missing before " + f;
    case 1:
      return "there is no " + d + " action in the plan before " + f;
    case 2:
      return "it cannot " + f + " without doing " + d + " first";
    case 3:
      return "the plan skipped " + d + ", which is needed before " + f;
    case 4:
      return "it forgot to " + d + " before trying to " + f;
    case 5:
      return "the robot should " + d + " before it can " + f;
    default:
      return "the plan lacks " + d + " ahead of " + f;
  }
}

std::string clause(const Injection& inj, int k) {
  const EpisodeStep& step = inj.episode.steps.at(static_cast<size_t>(inj.explained_step));
  switch (inj.family) {
    case Family::kWrongOrder:
      return wrong_order_clause(inj, k);
    case Family::kDropped:
      return dropped_clause(inj, step, k);
    case Family::kBlocking:
      return inj.claim.pred == Pred::kOccupied ? occupied_clause(inj, step, k)
                                               : blocking_clause(inj, step, k);
    case Family::kActionFailed:
      return action_failed_clause(step, k);
    case Family::kMissing:
      return missing_clause(inj, k);
  }
  return "";
}

// The authors' templates, read off CounterFactual_generated.json (every explanation of its 620
// records is one of these with objects, actions and the task filled in; counts per family: 2
// wrong order, 4 dropped, 4 blocking, 4 action failed, 4 missing).
std::string authors_sentence(const Injection& inj, const std::string& task, int k) {
  const EpisodeStep& step = inj.episode.steps.at(static_cast<size_t>(inj.explained_step));
  const Proposition& c = inj.claim;
  switch (inj.family) {
    case Family::kWrongOrder: {
      // before(p, q): "it p before doing - q" / "q after p".
      const std::string p = plan_text(inj.claim_written[0]);
      const std::string q = plan_text(inj.claim_written[1]);
      if (k == 0) return "The robot fails because it " + p + " before doing - " + q;
      return "Wrong plan - " + q + " after " + p;
    }
    case Family::kDropped: {
      const std::string x = display_name(c.objects[0]);
      const std::string y = display_name(step.action.object);
      switch (k) {
        case 0:
          return "dropped " + x + " while moving";
        case 1:
          return x + " was dropped by the robot.";
        case 2:
          return "Robot failed to keep " + x + " in the gripper while moving to " + y + ".";
        default:
          return "The robot failed to do " + task + " because it dropped " + x +
                 " while moving to " + y;
      }
    }
    case Family::kBlocking: {
      const std::string b = display_name(c.objects[0]);
      const std::string t = display_name(c.objects[1]);
      switch (k) {
        case 0:
          return "The robot failed to perform " + to_thor(step.action) + " because " + b +
                 " is blocking " + t;
        case 1:
          return "Robot could not " + plan_text(step.action) + " because " + b + " is blocking " +
                 t;
        case 2:
          return b + " is blocking " + t;
        default:
          return t + " is being blocked by " + b;
      }
    }
    case Family::kActionFailed: {
      const std::string thor = to_thor(step.action);
      switch (k) {
        case 0:
          return "Failed to do " + thor;
        case 1:
          return "The robot failed to perform " + task + " because it failed to execute " + thor +
                 ".";
        case 2:
          return "The robot failed to complete " + task + " because it failed to execute " + thor;
        default:
          // "did not put_in mug": REFLECT's action name, the first argument's display name.
          return "The robot failed to perform " + task + " because did not " +
                 action_name(step.action.kind) + " " + display_name(step.action.object);
      }
    }
    case Family::kMissing: {
      // missing_before(d, f): d is the missing step, f the step that fails. The first template
      // names d where it says "execute" and f where it says "did not do", as the authors' file
      // does (its stray parenthesis kept).
      const std::string d = plan_text(inj.claim_written[0]);
      const std::string f = plan_text(inj.claim_written[1]);
      switch (k) {
        case 0:
          return "Robot failed to execute - " + d + ") because it did not do " + f +
                 " before executing it.";
        case 1:
          return "The robot failed because the step of " + d + " is missing before " + f;
        case 2:
          return "The robot failed because there is no " + d + " action in the plan before " + f +
                 ".";
        default:
          return "The robot can't " + f + " without doing " + d + " before.";
      }
    }
  }
  return "";
}

}  // namespace

int phrasing_count(Family) { return kLeads * kClauses; }

int authors_phrasing_count(Family family) { return family == Family::kWrongOrder ? 2 : 4; }

std::optional<std::string> explain_authors(const Injection& inj, const std::string& task, int k) {
  if (inj.family == Family::kBlocking && inj.claim.pred == Pred::kOccupied) return std::nullopt;
  return authors_sentence(inj, task, k % authors_phrasing_count(inj.family));
}

std::string refinement_template(const std::string& task,
                                const std::string& action,
                                const std::string& time) {
  return lead(5, task, "it was unable to perform " + action + " at " + time);
}

std::string explain(const Injection& inj, const std::string& task, int k) {
  return lead(k % kLeads, task, clause(inj, (k / kLeads) % kClauses));
}

}  // namespace cohex::generator
