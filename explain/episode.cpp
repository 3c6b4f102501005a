#include "explain/episode.h"

#include <set>

#include "core/error.h"
#include "core/file_kind.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/json_record.h"
#include "rules/actions.h"

namespace cohex::explain {

const GraphNode* SceneGraph::find(const std::string& id) const {
  for (const auto& n : nodes) {
    if (n.id == id) return &n;
  }
  return nullptr;
}

std::string SceneGraph::held() const {
  for (const auto& e : edges) {
    if (e.target == rules::kGripperId) return e.source;
  }
  return "";
}

bool SceneGraph::operator==(const SceneGraph& o) const {
  if (nodes.size() != o.nodes.size() || !(edges == o.edges)) return false;
  for (size_t k = 0; k < nodes.size(); ++k) {
    const auto& a = nodes[k];
    const auto& b = o.nodes[k];
    if (a.id != b.id || a.name != b.name || a.type != b.type || a.states != b.states) return false;
  }
  return true;
}

namespace {

using record::array_field;
using record::int_field;
using record::optional_bool;
using record::optional_string;
using record::string_field;

SceneGraph parse_graph(const Json& doc, const std::string& where) {
  if (!doc.is_object()) throw UserError(where + ": must be an object with nodes and edges");
  SceneGraph g;
  std::set<std::string> ids;
  const Json& nodes = array_field(doc, "nodes", where);
  for (size_t k = 0; k < nodes.size(); ++k) {
    std::string w = where + ".nodes[" + std::to_string(k) + "]";
    if (!nodes[k].is_object()) throw UserError(w + ": must be an object");
    GraphNode n;
    n.id = string_field(nodes[k], "id", w);
    if (n.id.empty()) throw UserError(w + ": field \"id\" is empty");
    if (!ids.insert(n.id).second) throw UserError(w + ": duplicate node id \"" + n.id + "\"");
    n.name = optional_string(nodes[k], "name", w);
    if (n.name.empty()) n.name = rules::display_name(n.id);
    n.type = optional_string(nodes[k], "type", w);
    if (n.type.empty()) n.type = rules::type_name_of_id(n.id);
    if (nodes[k].contains("states")) {
      const Json& states = array_field(nodes[k], "states", w);
      for (size_t s = 0; s < states.size(); ++s) {
        if (!states[s].is_string()) {
          throw UserError(w + ": field \"states[" + std::to_string(s) + "]\" must be a string");
        }
        n.states.push_back(states[s].get<std::string>());
      }
    }
    g.nodes.push_back(std::move(n));
  }
  const Json& edges = array_field(doc, "edges", where);
  for (size_t k = 0; k < edges.size(); ++k) {
    std::string w = where + ".edges[" + std::to_string(k) + "]";
    if (!edges[k].is_object()) throw UserError(w + ": must be an object");
    rules::GraphEdge e;
    e.source = string_field(edges[k], "source", w);
    e.target = string_field(edges[k], "target", w);
    std::string rel = string_field(edges[k], "relation", w);
    auto r = rules::parse_relation(rel);
    if (!r) {
      throw UserError(w + ": field \"relation\": unknown relation \"" + rel +
                      "\" (expected inside, on_top, left_of, right_of or beside)");
    }
    e.relation = *r;
    for (const auto* id : {&e.source, &e.target}) {
      if (!ids.count(*id)) throw UserError(w + ": names no node of the graph: \"" + *id + "\"");
    }
    g.edges.push_back(e);
  }
  return g;
}

// An action argument as a node id of the graph: the id itself, else the first node of its
// (alias-resolved) type, as the simulator resolves bare types ("SinkBasin" -> "Sink").
std::string resolve_argument(const SceneGraph& g, const std::string& arg) {
  if (g.find(arg)) return arg;
  std::string type = arg;
  if (const auto* t = rules::find_type(arg)) type = t->name;
  for (const auto& n : g.nodes) {
    if (n.type == type || rules::type_name_of_id(n.id) == type) return n.id;
  }
  return "";
}

// One coherence letter of the ground truth: "E", "N" or "C".
Coherence expected_label(const Json& doc, const char* key, const std::string& where) {
  const std::string text = string_field(doc, key, where);
  const auto label = parse_coherence(text);
  if (!label) {
    throw UserError(where + ": field \"" + key + "\" is \"" + text +
                    "\"; expected \"E\", \"N\" or \"C\"");
  }
  return *label;
}

// The ground truth: the "expected" object datagen writes, or, in episodes written before it,
// the generator's labels beside the triplet ("label", "L_plan_exp", "L_obs_exp"; the template's
// verdict is then unknown and taken as ⊭). Neither: no ground truth (a user's own episode).
std::optional<ExpectedVerdicts> parse_expected(const Json& doc, const std::string& where) {
  ExpectedVerdicts out;
  if (doc.contains("expected") && !doc["expected"].is_null()) {
    const Json& e = doc["expected"];
    const std::string w = where + ": expected";
    if (!e.is_object()) throw UserError(w + ": must be a JSON object");
    out.text = expected_label(e, "text", w);
    out.plan = expected_label(e, "plan", w);
    out.scene = expected_label(e, "scene", w);
    out.template_text = expected_label(e, "template", w);
    return out;
  }
  if (!doc.contains("label") || !doc.contains("L_plan_exp") || !doc.contains("L_obs_exp")) {
    return std::nullopt;
  }
  out.text = expected_label(doc, "label", where);
  out.plan = expected_label(doc, "L_plan_exp", where);
  out.scene = expected_label(doc, "L_obs_exp", where);
  return out;
}

// The plan: each step an object as datagen writes it, or just REFLECT's action string; a step
// without text gets the plan text of its action.
std::vector<PlanStep> parse_plan(const Json& plan, const std::string& where) {
  std::vector<PlanStep> out;
  for (size_t k = 0; k < plan.size(); ++k) {
    std::string w = where + ": plan[" + std::to_string(k) + "]";
    PlanStep s;
    if (plan[k].is_string()) {
      s.action = plan[k].get<std::string>();
    } else if (plan[k].is_object()) {
      s.action = string_field(plan[k], "action", w);
      s.text = optional_string(plan[k], "text", w);
      s.time = optional_string(plan[k], "time", w);
      s.executed = optional_bool(plan[k], "executed", false, w);
      s.ok = optional_bool(plan[k], "ok", true, w);
      s.reason = optional_string(plan[k], "reason", w);
    } else {
      throw UserError(w + ": must be an object or an action string");
    }
    rules::Action a = rules::parse_action(s.action, w + ": field \"action\"");
    if (s.text.empty()) s.text = rules::plan_text(a);
    out.push_back(std::move(s));
  }
  return out;
}

// The failure step and the explained step inside a plan of `n` steps.
void check_steps(const Episode& ep, int n, const std::string& where) {
  if (ep.failure_step < 0) {
    throw UserError(where + ": field \"failure_step\" is " + std::to_string(ep.failure_step) +
                    ": the run did not fail, there is no failure to explain");
  }
  if (ep.failure_step >= n) {
    throw UserError(where + ": field \"failure_step\" is " + std::to_string(ep.failure_step) +
                    " but the plan has " + std::to_string(n) + " steps");
  }
  if (ep.explained_step >= n) {
    throw UserError(where + ": field \"explained_step\" is " + std::to_string(ep.explained_step) +
                    " but the plan has " + std::to_string(n) + " steps");
  }
}

// The scene graph after each executed step, one per step in order, at least up to the failure.
std::vector<SceneGraph> parse_observations(const Json& doc,
                                           int failure_step,
                                           const std::string& where) {
  std::vector<SceneGraph> after;
  const Json& obs = array_field(doc, "observations", where);
  for (size_t k = 0; k < obs.size(); ++k) {
    std::string w = where + ": observations[" + std::to_string(k) + "]";
    if (!obs[k].is_object()) throw UserError(w + ": must be an object with step and graph");
    int step = int_field(obs[k], "step", w);
    if (step != static_cast<int>(k)) {
      throw UserError(w + ": field \"step\" is " + std::to_string(step) + ", expected " +
                      std::to_string(k) + " (one observation per executed step, in order)");
    }
    after.push_back(parse_graph(record::field(obs[k], "graph", w), w + ": graph"));
  }
  if (static_cast<int>(after.size()) <= failure_step) {
    throw UserError(where + ": field \"observations\" has " + std::to_string(after.size()) +
                    " scene graphs but the failure step " + std::to_string(failure_step) +
                    " needs one per step 0.." + std::to_string(failure_step));
  }
  return after;
}

// Marks each observed step executed and resolves its action's arguments (its "resolved" action
// when the plan gives one) to node ids of the scene graph after it.
void resolve_arguments(const Json& plan, const std::string& where, Episode* ep) {
  for (size_t k = 0; k < ep->after.size() && k < ep->plan.size(); ++k) {
    PlanStep& s = ep->plan[k];
    s.executed = true;
    std::string w = where + ": plan[" + std::to_string(k) + "]";
    std::string resolved = s.action;
    if (plan[k].is_object()) {
      std::string r = optional_string(plan[k], "resolved", w);
      if (!r.empty()) resolved = r;
    }
    rules::Action a = rules::parse_action(resolved, w + ": field \"resolved\"");
    for (const auto& arg : rules::action_objects(a)) {
      std::string id = resolve_argument(ep->after[k], arg);
      // The failing step may act on an object that is not in the scene at all: in a "missing"
      // failure the step that would have made it (slicing the bread) was skipped. That absence
      // is the failure, not a malformed episode; the observation shows the rest, as
      // generator::observe does.
      const bool failed = static_cast<int>(k) == ep->failure_step ||
                          (plan[k].is_object() && plan[k].contains("ok") &&
                           plan[k]["ok"].is_boolean() && !plan[k]["ok"].get<bool>());
      if (id.empty() && failed) continue;
      if (id.empty()) {
        throw UserError(w + ": argument \"" + arg + "\" of " + resolved +
                        " names no node of the scene graph after the step");
      }
      s.arguments.push_back(id);
    }
  }
}

}  // namespace

Episode parse_episode(const Json& doc, const std::string& where) {
  if (!doc.is_object()) throw UserError(where + ": must be a JSON object");
  Episode ep;
  ep.source = where;
  ep.task_id = optional_string(doc, "task_id", where);
  ep.task = string_field(doc, "task", where);
  ep.task_type = optional_string(doc, "task_type", where);
  ep.explanation = string_field(doc, "explanation", where);
  ep.failure_type = optional_string(doc, "failure_type", where);
  ep.variant = optional_string(doc, "variant", where);
  ep.expected = parse_expected(doc, where);
  ep.failure_step = int_field(doc, "failure_step", where);
  if (doc.contains("explained_step") && !doc["explained_step"].is_null()) {
    ep.explained_step = int_field(doc, "explained_step", where);
  }
  const Json& plan = array_field(doc, "plan", where);
  if (plan.empty()) throw UserError(where + ": field \"plan\" is empty");
  ep.plan = parse_plan(plan, where);
  check_steps(ep, static_cast<int>(ep.plan.size()), where);
  if (doc.contains("initial")) ep.initial = parse_graph(doc["initial"], where + ": initial");
  ep.after = parse_observations(doc, ep.failure_step, where);
  if (ep.initial.nodes.empty()) ep.initial = ep.after.front();
  resolve_arguments(plan, where, &ep);
  return ep;
}

namespace {

Json read_doc(const std::filesystem::path& path) {
  const std::string source = path.string();
  check_exists(source, "--episode");
  const std::string text = read_file(path);
  switch (const FileKind kind = sniff_file_kind(text)) {
    case FileKind::kEpisodes:
    case FileKind::kGeneratorConfig:  // one object: parse_episode names what it lacks
    case FileKind::kJsonLinesOther:
    case FileKind::kJsonMalformed:
    case FileKind::kJsonOther:
      break;
    default:
      throw UserError(wrong_kind_message(source, kind, "--episode", kExpectedEpisodes));
  }
  Json doc = parse_json(text, source);
  if (!doc.is_array() && !doc.is_object()) {
    throw UserError(path.string() + ": expected an episode object or an array of episodes");
  }
  return doc;
}

}  // namespace

int count_episodes(const std::filesystem::path& path) {
  Json doc = read_doc(path);
  return doc.is_array() ? static_cast<int>(doc.size()) : 1;
}

Episode read_episode(const std::filesystem::path& path, int index) {
  Json doc = read_doc(path);
  const int n = doc.is_array() ? static_cast<int>(doc.size()) : 1;
  if (index < 0 || index >= n) {
    throw UserError(path.string() + ": --index " + std::to_string(index) +
                    " is out of range (the file holds " + std::to_string(n) + " episode" +
                    (n == 1 ? "" : "s") + ")");
  }
  const Json& one = doc.is_array() ? doc[static_cast<size_t>(index)] : doc;
  return parse_episode(one, path.string() + ": episode " + std::to_string(index));
}

}  // namespace cohex::explain
