#include "generator/generator.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <tuple>
#include <unordered_set>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/labels.h"
#include "core/paths.h"
#include "core/progress.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "generator/scale.h"
#include "generator/unobserved_claims.h"

namespace cohex::generator {

using data::observation_premise;
using data::plan_premise;
using rules::action_objects;
using rules::format_clock;
using rules::holds_in;
using rules::kOpenable;
using rules::kToggleable;
using rules::label_observation_pair;
using rules::label_plan_pair;
using rules::plan_facts;
using rules::plan_text;
using rules::Pred;
using rules::resolve_action;
using rules::step_seconds;
using rules::StepContext;
using rules::to_thor;

namespace {

const char* const kTokenAlphabet = "abcdefghijklmnopqrstuvwxyz0123456789";

// When a cell of the plain generator gives up: after this many attempts in a row that made no
// record (max_attempts x its quota alone grows with the count). It draws with replacement, so near
// the end of a cell's distinct space nearly every draw repeats a pair it has. The bound lies above
// what the committed configs' data needs, so their output is unchanged: the longest such run among
// them is 240 907 attempts (paper-cf-authors-80.json at 6200, a request beyond its space) and 90
// 135 (the offline recipe's 20 000 of seen-plus-new-authors-80.json).
constexpr long long kGiveUpAfter = 250000;

std::set<std::string> mentioned_objects(const std::vector<ObservationItem>& items,
                                        const Action& resolved) {
  std::set<std::string> out;
  for (const auto& it : items) {
    for (const auto& f : it.facts) {
      if (f.pred != Pred::kState) out.insert(f.objects.begin(), f.objects.end());
      if (f.pred == Pred::kState) out.insert(f.objects[0]);
    }
  }
  for (const auto& id : action_objects(resolved)) out.insert(id);
  return out;
}

// One (task, family, variant) cell of the quota table.
struct Cell {
  const TaskSpec* task;
  Family family;
  bool contradicting;
  double exact;  // weight, then the exact share of the count
  int quota;
};

// Largest-remainder rounding of one vector of shares to `total` units (ties: lower index).
std::vector<int> round_shares(const std::vector<double>& exact, int total) {
  std::vector<int> out(exact.size());
  int assigned = 0;
  for (size_t i = 0; i < exact.size(); ++i) {
    out[i] = static_cast<int>(exact[i]);
    assigned += out[i];
  }
  std::vector<size_t> order(exact.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return exact[a] - out[a] > exact[b] - out[b]; });
  for (size_t i = 0; assigned < total && !order.empty(); ++i, ++assigned)
    out[order[i % order.size()]]++;
  return out;
}

// Quotas whose task totals and family-variant totals are both the rounded shares of their
// margins (so a config with the authors' counts reproduces both of the authors' margins): the
// cells' floors, then the remaining units to the cells of rows and columns that still need
// them, largest remainder first. Cells are laid out task-major, 10 family-variants per task.
void apportion(std::vector<Cell>* cells, size_t n_tasks, int count) {
  const size_t n_fam = cells->size() / std::max<size_t>(1, n_tasks);
  double total = 0;
  for (const auto& c : *cells) total += c.exact;
  std::vector<double> row_exact(n_tasks, 0), col_exact(n_fam, 0);
  for (size_t i = 0; i < cells->size(); ++i) {
    auto& c = (*cells)[i];
    c.exact = c.exact / total * count;
    c.quota = static_cast<int>(c.exact);
    row_exact[i / n_fam] += c.exact;
    col_exact[i % n_fam] += c.exact;
  }
  std::vector<int> row_need = round_shares(row_exact, count);
  std::vector<int> col_need = round_shares(col_exact, count);
  for (size_t i = 0; i < cells->size(); ++i) {
    row_need[i / n_fam] -= (*cells)[i].quota;
    col_need[i % n_fam] -= (*cells)[i].quota;
  }
  while (true) {
    long best = -1;
    for (size_t pass = 0; pass < 2 && best < 0; ++pass) {
      for (size_t i = 0; i < cells->size(); ++i) {
        const auto& c = (*cells)[i];
        if (c.exact <= 0 || row_need[i / n_fam] <= 0) continue;
        if (pass == 0 && col_need[i % n_fam] <= 0) continue;
        if (best < 0 || c.exact - c.quota > (*cells)[static_cast<size_t>(best)].exact -
                                                (*cells)[static_cast<size_t>(best)].quota) {
          best = static_cast<long>(i);
        }
      }
    }
    if (best < 0) break;
    (*cells)[static_cast<size_t>(best)].quota++;
    row_need[static_cast<size_t>(best) / n_fam]--;
    col_need[static_cast<size_t>(best) % n_fam]--;
  }
}

}  // namespace

// Adds up to `max_extra` distractor objects on the task's surfaces, some beside a neighbour.
Scene randomize_scene(const Scene& base, const TaskSpec& task, int max_extra, Rng* rng) {
  Scene scene = base;
  std::vector<std::string> types;
  for (const auto& t : task.distractor_types) {
    if (scene.resolve(t).empty()) types.push_back(t);
  }
  std::vector<std::string> surfaces;
  for (const auto& s : task.distractor_surfaces) {
    if (scene.find(s)) surfaces.push_back(s);
  }
  if (types.empty() || surfaces.empty() || max_extra <= 0) return scene;
  rng->shuffle(&types);
  size_t n = std::min(types.size(), rng->index(static_cast<size_t>(max_extra) + 1));
  for (size_t i = 0; i < n; ++i) {
    const std::string& surface = rng->choice(surfaces);
    std::vector<std::string> neighbours = scene.children(surface);
    Object o;
    o.id = types[i];
    o.parent = surface;
    o.parent_relation = Relation::kOnTop;
    scene.add_object(o, task.source + ": distractor");
    if (!neighbours.empty() && rng->chance(0.6)) {
      static const Relation kRel[] = {Relation::kLeftOf, Relation::kRightOf, Relation::kBeside};
      scene.add_spatial({types[i], kRel[rng->index(3)], rng->choice(neighbours)});
    }
  }
  return scene;
}

// The authors' scenes show appliances in states their plans never set ("fridge (open)",
// "microwave (closed and turned on)"): each fixed openable or toggleable object that no step of
// `plan` names is, with probability `share`, opened or switched on.
std::vector<std::string> background_appliances(const Scene& scene,
                                               const std::vector<Action>& plan) {
  std::set<std::string> touched;
  for (const Action& a : plan) {
    for (const auto& id : action_objects(resolve_action(scene, a))) touched.insert(id);
  }
  std::vector<std::string> ids;
  for (const Object& o : scene.objects()) {
    if (o.type && o.type->fixed() && !touched.count(o.id) &&
        (o.type->has(kOpenable) || o.type->has(kToggleable))) {
      ids.push_back(o.id);
    }
  }
  return ids;
}

void set_background_states(Scene* scene, const std::vector<Action>& plan, double share, Rng* rng) {
  if (share <= 0) return;
  const std::vector<std::string> ids = background_appliances(*scene, plan);
  for (const std::string& id : ids) {
    if (!rng->chance(share)) continue;
    Object* o = scene->find(id);
    // Both kinds (a microwave): open ("microwave (open and turned off)") or, as often, closed
    // and running ("microwave (closed and turned on)").
    bool openable = o->type->has(kOpenable), toggleable = o->type->has(kToggleable);
    if (openable && (!toggleable || rng->chance(0.5))) {
      o->state.open = true;
    } else {
      o->state.on = true;
    }
  }
}

std::vector<int> apportion_cells(const std::vector<double>& weights, size_t n_tasks, int count) {
  std::vector<Cell> cells;
  for (size_t i = 0; i < weights.size(); ++i) {
    cells.push_back({nullptr, Family::kActionFailed, false, weights[i], 0});
  }
  apportion(&cells, n_tasks, count);
  std::vector<int> out;
  for (const auto& c : cells) out.push_back(c.quota);
  return out;
}

std::vector<double> cell_weights(const GeneratorConfig& config,
                                 const std::vector<TaskSpec>& library,
                                 const std::vector<const TaskSpec*>& tasks) {
  for (const auto& [k, w] : config.task_weights) {
    if (!find_task(library, k)) {
      throw UserError("datagen config: task_weights: \"" + k + "\" is not in the task library");
    }
  }
  auto task_weight = [&](const TaskSpec* t) {
    for (const auto& [k, w] : config.task_weights) {
      if (k == t->name || k == t->task_type) return w;
    }
    return config.task_weights.empty() ? 1.0 : 0.0;
  };
  auto family_weight = [&](Family f, bool c) {
    auto it = config.family_weights.find(family_variant_name(f, c));
    if (it != config.family_weights.end()) return it->second;
    return config.family_weights.empty() ? 1.0 : 0.0;
  };
  std::vector<double> out;
  for (const TaskSpec* t : tasks) {
    for (Family f : kAllFamilies) {
      for (bool c : {false, true}) out.push_back(task_weight(t) * family_weight(f, c));
    }
  }
  return out;
}

std::vector<std::string> plan_until_failure_text(const Injection& inj, PlanStyle plan_style) {
  std::vector<std::string> out;
  for (int k = 0; k <= inj.explained_step; ++k) {
    out.push_back(plan_text(inj.episode.steps[static_cast<size_t>(k)].action, plan_style));
  }
  return out;
}

Triplet build_triplet(const Injection& inj,
                      const std::vector<ObservationItem>& items,
                      const std::string& explanation,
                      const Verdict& plan_v,
                      const Verdict& obs_v,
                      PlanStyle plan_style,
                      const std::string& variant_id) {
  const int i = inj.explained_step;
  const EpisodeStep& step = inj.episode.steps[static_cast<size_t>(i)];
  Triplet t;
  t.plan_until_failure = plan_until_failure_text(inj, plan_style);
  t.action = plan_text(step.action);
  for (const auto& item : items) t.observation.push_back(item.sentence);
  t.explanation = explanation;
  t.label = to_string(compose({plan_v.label, obs_v.label}));
  t.l_plan_exp = to_string(plan_v.label);
  t.l_obs_exp = to_string(obs_v.label);
  Json props;
  Json plan_props = Json::array();
  for (int k = 0; k <= i; ++k) {
    Proposition p;
    p.pred = Pred::kStep;
    p.step = k;
    p.actions = {inj.episode.steps[static_cast<size_t>(k)].resolved};
    plan_props.push_back(p.to_string());
  }
  Json obs_props = Json::array();
  for (const auto& item : items) {
    for (const auto& f : item.facts) obs_props.push_back(f.to_string());
  }
  Proposition att;
  att.pred = Pred::kAttempt;
  att.actions = {step.resolved};
  obs_props.push_back(att.to_string());
  props["plan"] = plan_props;
  props["observation"] = obs_props;
  props["explanation"] = Json::array({inj.claim.to_string()});
  if (!step.carried.empty()) props["carried"] = step.carried;
  t.extra["failure_type"] = family_name(inj.family);
  t.extra["variant"] = inj.contradicting ? "c" : "e";
  t.extra["propositions"] = props;
  t.extra["label_reasons"] = {{"plan", plan_v.why}, {"observation", obs_v.why}};
  t.extra["cause"] = inj.cause;
  t.extra["failure_step"] = inj.episode.failure_step;
  t.extra["explained_step"] = i;
  t.extra["scene_variant"] = variant_id;
  return t;
}

namespace {

// What fits: the largest count whose (family, variant) quotas are within what `made` holds of
// each group that fell short of its quota at `count`; a group that filled is no bound (a short
// run is told the count it can make, rather than only that it ran out). `cells` carry their
// shares of `base_count` (apportion); sets report->space_estimate and names the short groups in
// report->space_note.
void estimate_fit(const std::vector<Cell>& cells,
                  int base_count,
                  int count,
                  const std::vector<GeneratedRecord>& made,
                  GenerationReport* report) {
  // The groups: every (family, variant), in kAllFamilies order, _e before _c.
  struct Group {
    Family family;
    bool contradicting;
    double share = 0;
    int made = 0;
  };
  std::vector<Group> groups;
  for (Family f : kAllFamilies) {
    for (bool c : {false, true}) groups.push_back({f, c});
  }
  auto group_of = [&](Family f, bool c) -> Group& {
    return *std::find_if(groups.begin(), groups.end(),
                         [&](const Group& g) { return g.family == f && g.contradicting == c; });
  };
  for (const Cell& cell : cells) {
    group_of(cell.family, cell.contradicting).share += cell.exact / base_count;
  }
  for (const auto& r : made) group_of(r.injection.family, r.injection.contradicting).made++;
  const size_t n_groups = groups.size();
  auto quotas = [&](int n) {
    std::vector<double> exact(n_groups);
    for (size_t g = 0; g < n_groups; ++g) exact[g] = groups[g].share * n;
    return round_shares(exact, n);
  };
  const std::vector<int> asked = quotas(count);
  std::string note;
  for (size_t g = 0; g < n_groups; ++g) {
    if (groups[g].made >= asked[g]) continue;
    note += (note.empty() ? "" : ", ") +
            family_variant_name(groups[g].family, groups[g].contradicting) + " " +
            std::to_string(groups[g].made) + " of " + std::to_string(asked[g]);
  }
  auto fits = [&](int n) {
    const std::vector<int> q = quotas(n);
    for (size_t g = 0; g < n_groups; ++g) {
      if (groups[g].made < asked[g] && q[g] > groups[g].made) return false;
    }
    return true;
  };
  int lo = 0, hi = count;  // fits(lo), !fits(hi)
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    (fits(mid) ? lo : hi) = mid;
  }
  report->space_estimate = lo;
  report->space_note = note;
}

// The quota table of `tasks`: one cell per (task, family, variant), task-major (apportion's
// layout), each with its quota of config.count.
std::vector<Cell> quota_cells(const GeneratorConfig& config,
                              const std::vector<TaskSpec>& library,
                              const std::vector<const TaskSpec*>& tasks) {
  std::vector<Cell> cells;
  double total = 0;
  const std::vector<double> weights = cell_weights(config, library, tasks);
  size_t i = 0;
  for (const TaskSpec* t : tasks) {
    for (Family f : kAllFamilies) {
      for (bool c : {false, true}) {
        cells.push_back({t, f, c, weights[i], 0});
        total += weights[i++];
      }
    }
  }
  if (total <= 0) throw UserError("datagen config: every task or family weight is zero");
  apportion(&cells, tasks.size(), config.count);
  return cells;
}

// What one attempt drew before its failure injection: the record's world.
struct Draw {
  Scene scene;
  std::vector<Action> plan;
  std::vector<Proposition> goal;
  std::string variant_id;
  const std::vector<ObservationItem>* seed_sentences = nullptr;
};

// A record as drawn and worded, before its labels and pairs are checked.
struct Candidate {
  Injection injection;
  std::vector<ObservationItem> items;  // the observation
  std::string explanation;
  std::string phrasing_name;  // the wording's name ("3", "authors-1")
};

// The explanation wording an accepted record used, so that its contrast partner says the
// same: cohex's phrasing index, and the authors' template index (-1 = none).
struct Wording {
  int phrasing = 0;
  int authors = -1;
};

// The explanation of `inj` in wording `*w`: the authors' template w->authors where it can
// phrase the claim, else cohex's phrasing w->phrasing (w->authors becomes -1 then, so that a
// contrast partner falls back the same way). Returns {explanation, phrasing name}.
std::pair<std::string, std::string> explanation_in(const Injection& inj,
                                                   const std::string& task_name,
                                                   Wording* w) {
  if (w->authors >= 0) {
    if (auto theirs = explain_authors(inj, task_name, w->authors)) {
      return std::make_pair(*theirs, "authors-" + std::to_string(w->authors));
    }
    w->authors = -1;
  }
  return std::make_pair(explain(inj, task_name, w->phrasing), std::to_string(w->phrasing));
}

// The seed sentences that may join the observation of `step`: none that speaks of an object
// the observation already names (`used`), and none that says of an object of this scene what
// does not hold in it.
std::vector<ObservationItem> seed_context(const std::vector<ObservationItem>& seed_sentences,
                                          const std::set<std::string>& used,
                                          const EpisodeStep& step) {
  std::vector<ObservationItem> pool;
  for (const auto& s : seed_sentences) {
    bool keep = true;
    for (const auto& f : s.facts) {
      bool in_scene = false;
      for (const auto& o : f.objects) {
        keep = keep && used.count(o) == 0;
        bool names_object = f.pred != Pred::kState || &o == &f.objects[0];
        in_scene = in_scene || (names_object && step.after.find(o) != nullptr);
      }
      keep = keep && (!in_scene || holds_in(step.after, f));
    }
    if (keep) pool.push_back(s);
  }
  return pool;
}

// The plain generator over one run: the quota table, the random stream and what was made so
// far. run() fills each (family, variant) group of cells in turn; an accepted _e record may
// bring its contrast partner into the _c cell of the same task and family.
class Generator {
 public:
  Generator(const GeneratorConfig& config,
            const SeedPool* seeds,
            GenerationReport* report,
            const std::function<void(int)>& on_record,
            std::vector<Cell> cells);

  // The records of every cell, shuffled.
  std::vector<GeneratedRecord> run();

  const std::vector<Cell>& cells() const { return cells_; }

 private:
  void fill_group(Family f, bool contradicting);
  bool attempt(const Cell& cell, const Cell* partner_cell, int* partnered);
  Draw draw_world(const TaskSpec& task);
  std::vector<ObservationItem> render_observation(const Draw& d,
                                                  const Injection& inj,
                                                  Rng* r) const;
  bool accept(const Cell& cell,
              const Draw& d,
              Candidate candidate,
              const std::string& reject_prefix,
              const std::string* repeatable_plan_pair,
              std::string* plan_key_out);
  bool partner(
      const Cell& c_cell, const Draw& d, Wording w, Rng obs_rng, const std::string& e_plan_key);

  const GeneratorConfig& config_;
  const SeedPool* seeds_;
  GenerationReport& rep_;
  const std::function<void(int)>& on_record_;
  const std::vector<Cell> cells_;
  // Each _e cell's contrast cell: the _c cell of the same task and family.
  std::map<const Cell*, const Cell*> contrast_cell_;
  Rng rng_;
  std::unordered_set<std::string> seen_pairs_, seen_ids_;
  std::vector<GeneratedRecord> records_;
  std::map<const Cell*, int> partnered_;  // contrast partners made into each _c cell
};

Generator::Generator(const GeneratorConfig& config,
                     const SeedPool* seeds,
                     GenerationReport* report,
                     const std::function<void(int)>& on_record,
                     std::vector<Cell> cells)
    : config_(config),
      seeds_(seeds),
      rep_(*report),
      on_record_(on_record),
      cells_(std::move(cells)),
      rng_(config.seed) {
  for (const Cell& e : cells_) {
    if (e.contradicting) continue;
    for (const Cell& c : cells_) {
      if (c.contradicting && c.task == e.task && c.family == e.family) contrast_cell_[&e] = &c;
    }
  }
}

std::vector<GeneratedRecord> Generator::run() {
  for (Family f : kAllFamilies) {
    for (bool c : {false, true}) fill_group(f, c);
  }
  rng_.shuffle(&records_);
  return std::move(records_);
}

// Fills the cells of one (family, variant); what a task cannot supply (e.g. duplicates
// exhausted) moves to the next task of the same family and variant, and a second pass gives
// the remainder to the group's cells in order again.
void Generator::fill_group(Family f, bool contradicting) {
  int carry = 0;
  std::vector<const Cell*> group;
  for (const auto& cell : cells_) {
    if (cell.family == f && cell.contradicting == contradicting) group.push_back(&cell);
  }
  // Cells that gave up on a run of fruitless attempts: a second pass would only repeat it.
  std::set<const Cell*> exhausted;
  for (int pass = 0; pass < 2; ++pass) {
    for (const Cell* cell : group) {
      // A _c cell's contrast partners (made beside its _e cell's records) count to its quota.
      int want = (pass == 0 ? cell->quota - partnered_[cell] : 0) + carry;
      if (pass == 0 && cell->quota == 0 && carry == 0) continue;
      if (exhausted.count(cell)) continue;
      const auto pair = contrast_cell_.find(cell);
      const Cell* c_cell = pair == contrast_cell_.end() ? nullptr : pair->second;
      int got = 0, tries = 0;
      long long fruitless = 0;
      while (got < want && tries < config_.max_attempts * std::max(1, want)) {
        ++tries;
        bool room = config_.contrast_share > 0 && c_cell && partnered_[c_cell] < c_cell->quota;
        if (attempt(*cell, room ? c_cell : nullptr, room ? &partnered_[c_cell] : nullptr)) {
          ++got;
          fruitless = 0;
          continue;
        }
        if (++fruitless >= kGiveUpAfter) {
          exhausted.insert(cell);
          break;
        }
      }
      carry = want - got;
      if (pass == 1 && carry == 0) break;
    }
    if (carry == 0) break;
  }
  if (carry > 0) {
    rep_.warnings.push_back(family_variant_name(f, contradicting) + ": " + std::to_string(carry) +
                            " record(s) could not be generated");
  }
}

// The world of one attempt: a variant of the task, its scene with distractors, and (with seed
// episodes) a seed plan instead of the variant's in config.seed_plan_share of draws.
Draw Generator::draw_world(const TaskSpec& task) {
  const TaskVariant& variant = task.variants[rng_.index(task.variants.size())];
  Draw d;
  d.scene = randomize_scene(variant.scene, task, config_.extra_objects, &rng_);
  d.plan = variant.plan;
  d.goal = variant.goal;
  d.variant_id = variant.id;
  if (seeds_) {
    auto sit = seeds_->sentences.find(task.task_type);
    if (sit != seeds_->sentences.end() && !sit->second.empty()) d.seed_sentences = &sit->second;
    auto pit = seeds_->plans.find(task.task_type);
    if (pit != seeds_->plans.end() && !pit->second.empty() &&
        rng_.chance(config_.seed_plan_share)) {
      size_t k = rng_.index(pit->second.size());
      d.plan = pit->second[k];
      d.goal.clear();  // a seed plan stops at its failure: it need not reach the goal
      d.variant_id = "seed:" + std::to_string(k) + "@" + variant.id;
    }
  }
  set_background_states(&d.scene, d.plan, config_.background_state_share, &rng_);
  return d;
}

// The observation of the explained step, with seed context and hidden claim evidence.
std::vector<ObservationItem> Generator::render_observation(const Draw& d,
                                                           const Injection& inj,
                                                           Rng* r) const {
  const EpisodeStep& step = inj.episode.steps[static_cast<size_t>(inj.explained_step)];
  ObservationOptions obs_opt = config_.observation;
  if (d.seed_sentences) obs_opt.max_distractors = 0;
  std::vector<ObservationItem> items = observe_explained_step(inj, obs_opt, r);
  if (d.seed_sentences && config_.observation.max_distractors > 0) {
    std::vector<ObservationItem> pool =
        seed_context(*d.seed_sentences, mentioned_objects(items, step.resolved), step);
    r->shuffle(&pool);
    size_t n = std::min(pool.size(),
                        r->index(static_cast<size_t>(config_.observation.max_distractors) + 1));
    for (size_t k = 0; k < n; ++k)
      items.insert(items.begin() + static_cast<long>(r->index(items.size() + 1)), pool[k]);
  }
  hide_claim_evidence(inj, config_.missing_c_unobserved_share, r, &items);
  return items;
}

// Labels, checks and keeps a rendered record; true when it was accepted. `repeatable_plan_pair`
// (a contrast partner's) is a plan pair the record may share with its partner; `plan_key_out`,
// when set, receives the record's plan pair as the duplicate check keys it.
bool Generator::accept(const Cell& cell,
                       const Draw& d,
                       Candidate candidate,
                       const std::string& reject_prefix,
                       const std::string* repeatable_plan_pair,
                       std::string* plan_key_out) {
  const TaskSpec& task = *cell.task;
  Injection& inj = candidate.injection;
  std::vector<ObservationItem>& items = candidate.items;
  const int i = inj.explained_step;
  auto [plan_v, obs_v] = label_record(inj.episode, i, items, {inj.claim});
  Coherence label = compose({plan_v.label, obs_v.label});
  Coherence expected = cell.contradicting ? Coherence::kC : Coherence::kE;
  if (label != expected) {
    rep_.rejected[reject_prefix + "rule label " + to_string(label) + " for " +
                  family_variant_name(cell.family, cell.contradicting)]++;
    return false;
  }
  GeneratedRecord rec;
  rec.triplet = build_triplet(inj, items, candidate.explanation, plan_v, obs_v, config_.plan_style,
                              d.variant_id);
  Triplet& t = rec.triplet;
  std::string plan_key = plan_premise(t) + "\t" + t.explanation;
  std::string obs_key = observation_premise(t) + "\t" + t.explanation;
  bool plan_repeat = repeatable_plan_pair && plan_key == *repeatable_plan_pair;
  if ((seen_pairs_.count(plan_key) && !plan_repeat) || seen_pairs_.count(obs_key)) {
    rep_.rejected[reject_prefix + "duplicate (premise, hypothesis) pair"]++;
    return false;
  }
  std::string id;
  do {
    id = task.task_type + "-" + rng_.token(8, kTokenAlphabet) + "-autogen_" +
         family_variant_name(cell.family, cell.contradicting);
  } while (seen_ids_.count(id));
  t.task_id = id;
  seen_pairs_.insert(plan_key);
  seen_pairs_.insert(obs_key);
  seen_ids_.insert(id);
  if (plan_key_out) *plan_key_out = plan_key;
  rec.task = &task;
  rec.scene_variant = d.variant_id;
  rec.injection = std::move(inj);
  rec.observation = std::move(items);
  rec.explanation_phrasing = std::string(family_name(cell.family)) + "/" + candidate.phrasing_name;
  records_.push_back(std::move(rec));
  if (on_record_) on_record_(static_cast<int>(records_.size()));
  return true;
}

// The _c partner of an accepted _e record (contrast_share): the same world, explained step
// and claim (wrong order: the same swapped plan, the claim reversed; missing: the claim, the
// plan whole), the run failing for another reason, the observation drawn from `obs_rng` (the
// state the _e record's draw started from, so that its distractors and wording match where the
// scenes allow), and the same explanation wording. The two pairs differ where the label does;
// that is the point. `records_.back()` is the _e record.
bool Generator::partner(
    const Cell& c_cell, const Draw& d, Wording w, Rng obs_rng, const std::string& e_plan_key) {
  const Injection& e_inj = records_.back().injection;
  const std::string e_id = records_.back().triplet.task_id;
  auto matches = [&](std::vector<Injection> candidates) {
    std::vector<Injection> out;
    for (auto& c : candidates) {
      // A missing step's _e run lacks the step, so its explained step has another index.
      bool same_step =
          c.explained_step == e_inj.explained_step || c_cell.family == Family::kMissing;
      bool same = same_step && (c_cell.family == Family::kWrongOrder ? c.plan == e_inj.plan
                                                                     : c.claim == e_inj.claim);
      if (same) out.push_back(std::move(c));
    }
    return out;
  };
  std::vector<Injection> matching =
      matches(enumerate_injections(d.scene, d.plan, d.goal, c_cell.family,
                                   /*contradicting=*/true, config_.injection, &rng_));
  // The random draw may have taken other blockers or a later step than the claim needs; every
  // way of the choices then (left stands for left or right of a blocking record's blocker).
  if (matching.empty()) {
    matching = matches(enumerate_all_injections(d.scene, d.plan, d.goal, c_cell.family,
                                                /*contradicting=*/true, config_.injection));
  }
  if (matching.empty()) {
    rep_.rejected["contrast partner: no _c injection shares the step and claim"]++;
    return false;
  }
  Candidate candidate;
  candidate.injection = std::move(matching[rng_.index(matching.size())]);
  candidate.items = render_observation(d, candidate.injection, &obs_rng);
  std::tie(candidate.explanation, candidate.phrasing_name) =
      explanation_in(candidate.injection, c_cell.task->name, &w);
  if (!accept(c_cell, d, std::move(candidate), "contrast partner: ", &e_plan_key, nullptr)) {
    return false;
  }
  records_.back().triplet.extra["contrast_of"] = e_id;  // the _e record it was made beside
  return true;
}

// One attempt at a record for a cell; true when it was accepted. With contrast_share, an
// accepted _e record may bring its _c partner into `partner_cell` (counted in *partnered).
bool Generator::attempt(const Cell& cell, const Cell* partner_cell, int* partnered) {
  const TaskSpec& task = *cell.task;
  Draw d = draw_world(task);
  auto candidates = enumerate_injections(d.scene, d.plan, d.goal, cell.family, cell.contradicting,
                                         config_.injection, &rng_);
  if (candidates.empty()) {
    rep_.rejected["no injection fits the sampled scene"]++;
    return false;
  }
  Candidate candidate;
  candidate.injection = candidates[rng_.index(candidates.size())];
  // The partner's observation is drawn from the state this one's starts from.
  std::optional<Rng> obs_start;
  if (partner_cell) obs_start = rng_;
  candidate.items = render_observation(d, candidate.injection, &rng_);
  Wording w;
  w.phrasing = static_cast<int>(rng_.index(static_cast<size_t>(phrasing_count(cell.family))));
  // Drawn only when asked for, so that configs without the key generate what they always did.
  if (config_.authors_phrasing_share > 0 && rng_.chance(config_.authors_phrasing_share)) {
    w.authors =
        static_cast<int>(rng_.index(static_cast<size_t>(authors_phrasing_count(cell.family))));
  }
  std::tie(candidate.explanation, candidate.phrasing_name) =
      explanation_in(candidate.injection, task.name, &w);
  std::string e_plan_key;
  if (!accept(cell, d, std::move(candidate), "", nullptr, &e_plan_key)) {
    return false;
  }
  // Drawn only when asked for, as above.
  if (partner_cell && rng_.chance(config_.contrast_share)) {
    if (partner(*partner_cell, d, w, *obs_start, e_plan_key)) ++*partnered;
  }
  return true;
}

}  // namespace

std::vector<GeneratedRecord> generate(const GeneratorConfig& config,
                                      const std::vector<TaskSpec>& library,
                                      const SeedPool* seeds,
                                      GenerationReport* report,
                                      const std::function<void(int)>& on_record) {
  GenerationReport local;
  GenerationReport& rep = report ? *report : local;
  rep = GenerationReport{};
  rep.requested = config.count;
  const std::vector<const TaskSpec*> tasks = selected_tasks(config, library);
  Generator generator(config, seeds, &rep, on_record, quota_cells(config, library, tasks));
  std::vector<GeneratedRecord> records = generator.run();
  rep.generated = static_cast<int>(records.size());
  if (rep.generated < config.count) {
    estimate_fit(generator.cells(), config.count, config.count, records, &rep);
  }
  return records;
}

}  // namespace cohex::generator
