// The generator: deterministic given a seed, the authors' family/label balance, no duplicate
// (premise, hypothesis) pairs, rule labels that replay, episodes that fail where recorded,
// output that `cohex split` accepts and seed episodes (the CLI:
// generator_cli_integration_test.cpp).

#include "generator/generator.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <regex>
#include <set>

#include "core/file_util.h"
#include "data/dataset.h"
#include "data/pairs.h"
#include "data/split.h"
#include "generator/family_compare.h"
#include "rules/rule_checker.h"
#include "tests/testing.h"

namespace cohex::generator {

using data::build_pairs;
using data::format_triplets_json;
using data::PairSplit;
using data::paper_split;
using data::parse_triplets_json;
using data::read_triplets_json;
using data::triplet_pairs;
using rules::action_objects;
using rules::ActionKind;
using rules::check_pair;
using rules::parse_observation_sentence;
using rules::Pred;
using rules::RuleCheck;
namespace {

std::string config_path(const std::string& name) {
  return (testing::source_dir() / "configs" / "datagen" / name).string();
}

std::vector<TaskSpec>& library() {
  static std::vector<TaskSpec> lib =
      read_task_library((testing::source_dir() / "configs" / "tasks").string());
  return lib;
}

std::vector<GeneratedRecord> run(uint64_t seed,
                                 int count = 0,
                                 const std::string& config = "paper-cf.json",
                                 const SeedPool* seeds = nullptr) {
  GeneratorConfig c = read_generator_config(config_path(config));
  c.seed = seed;
  if (count) c.count = count;
  GenerationReport rep;
  auto out = generate(c, library(), seeds, &rep);
  EXPECT_TRUE(rep.warnings.empty()) << rep.warnings.front();
  EXPECT_EQ(rep.generated, c.count);
  return out;
}

// family_variant → label → count, and task type → count.
std::map<std::string, std::map<std::string, int>> family_labels(const std::vector<Triplet>& ts) {
  std::map<std::string, std::map<std::string, int>> out;
  for (const auto& t : ts) {
    auto pos = t.task_id.find("autogen_");
    out[pos == std::string::npos ? "-" : t.task_id.substr(pos + 8)][t.label]++;
  }
  return out;
}

std::map<std::string, int> task_counts(const std::vector<Triplet>& ts) {
  std::map<std::string, int> out;
  for (const auto& t : ts) out[t.task_id.substr(0, t.task_id.find('-'))]++;
  return out;
}

const std::vector<GeneratedRecord>& paper() {
  static std::vector<GeneratedRecord> recs = run(2024);
  return recs;
}

TEST(Generator, SameSeedGivesByteIdenticalOutput) {
  std::string a = format_triplets_json(triplets_of(paper()));
  std::string b = format_triplets_json(triplets_of(run(2024)));
  EXPECT_EQ(a, b);
}

TEST(Generator, OtherSeedGivesOtherDataWithTheSameStatistics) {
  auto a = triplets_of(paper());
  auto b = triplets_of(run(99));
  EXPECT_NE(format_triplets_json(a), format_triplets_json(b));
  std::set<std::string> texts;
  for (const auto& t : a) texts.insert(t.explanation + "|" + t.observation.front());
  int shared = 0;
  for (const auto& t : b) shared += texts.count(t.explanation + "|" + t.observation.front());
  EXPECT_LT(shared, static_cast<int>(b.size()) / 4);
  EXPECT_EQ(family_labels(a), family_labels(b));
  EXPECT_EQ(task_counts(a), task_counts(b));
}

TEST(Generator, BalanceMatchesTheAuthorsCounterFactualFile) {
  auto authors =
      read_triplets_json((testing::coexp_dir() / "CounterFactual_generated.json").string());
  auto ours = triplets_of(paper());
  ASSERT_EQ(ours.size(), authors.size());
  EXPECT_EQ(family_labels(ours), family_labels(authors));
  EXPECT_EQ(task_counts(ours), task_counts(authors));
}

TEST(Generator, FamilyTableNextToTheAuthors) {
  auto authors =
      read_triplets_json((testing::coexp_dir() / "CounterFactual_generated.json").string());
  auto tables = family_comparison_tables(triplets_of(paper()), authors, "CF.json");
  ASSERT_EQ(tables.size(), 2u);
  ASSERT_EQ(tables[0].rows.size(), 10u);
  for (const auto& [family, c] : tables[0].rows) {
    // {count, C, E, N, ref count, ref C, ref E, ref N}: the same triplet labels per family.
    EXPECT_EQ(c[0], c[4]) << family;
    EXPECT_EQ(c[1], c[5]) << family;
    EXPECT_EQ(c[2], c[6]) << family;
    EXPECT_EQ(c[3], 0) << family;
  }
  // Pair labels as in the authors' file: only wrong order and missing speak to the plan.
  for (const auto& [family, c] : tables[1].rows) {
    bool plan_family = family.rfind("wrong_order", 0) == 0 || family.rfind("missing", 0) == 0;
    EXPECT_EQ(c[2] == 0, plan_family) << family;  // plan N
    EXPECT_EQ(c[8] == 0, plan_family) << family;  // ref plan N
  }
}

TEST(Generator, NoDuplicatePairsAndSplittable) {
  auto ts = triplets_of(paper());
  std::set<std::pair<std::string, std::string>> seen;
  for (const auto& t : ts) {
    for (const auto& p : triplet_pairs(t)) {
      EXPECT_TRUE(seen.insert({p.premise, p.hypothesis}).second)
          << "duplicate pair: " << p.premise << " / " << p.hypothesis;
    }
  }
  const std::regex id(R"(^(boilWater|heatPotato|makeCoffee|toastBread)-[a-z0-9]{8}-autogen_)"
                      R"((wrong_order|dropped|blocking|action-failed|missing)_[ec]$)");
  for (const auto& t : ts) EXPECT_TRUE(std::regex_match(t.task_id, id)) << t.task_id;
  // `cohex split` takes it as the counterfactual file.
  PairSplit split = paper_split(build_pairs({}, ts));
  EXPECT_EQ(split.train.size() + split.val.size() + split.test.size(), 2 * ts.size());
  // And it reads back through the dataset parser.
  auto back = parse_triplets_json(format_triplets_json(ts), "generated");
  EXPECT_EQ(back.size(), ts.size());
  EXPECT_EQ(back[0].extra.at("failure_type"), ts[0].extra.at("failure_type"));
}

TEST(Generator, LabelsComeFromTheRulesAndReplay) {
  std::map<std::string, int> by_variant_label;
  for (const auto& r : paper()) {
    const Triplet& t = r.triplet;
    const Injection& inj = r.injection;
    auto [pv, ov] = label_record(inj.episode, inj.explained_step, r.observation, {inj.claim});
    EXPECT_EQ(to_string(pv.label), t.l_plan_exp) << t.task_id;
    EXPECT_EQ(to_string(ov.label), t.l_obs_exp) << t.task_id;
    EXPECT_EQ(to_string(compose({pv.label, ov.label})), t.label) << t.task_id;
    EXPECT_EQ(t.extra.at("propositions").at("explanation")[0], inj.claim.to_string());
    // The recorded episode fails at the recorded step when replayed from its own scene.
    Episode replay =
        run_episode(inj.episode.initial, inj.plan, {}, inj.fault.step >= 0 ? &inj.fault : nullptr);
    EXPECT_EQ(replay.failure_step, t.extra.at("failure_step").get<int>()) << t.task_id;
    EXPECT_EQ(static_cast<int>(t.plan_until_failure.size()),
              t.extra.at("explained_step").get<int>() + 1);
    by_variant_label[t.extra.at("variant").get<std::string>() + t.label]++;
  }
  // _e records are E and _c records C by the rules (the generator keeps only those).
  EXPECT_EQ(by_variant_label.size(), 2u);
  EXPECT_GT(by_variant_label["eE"], 0);
  EXPECT_GT(by_variant_label["cC"], 0);
}

TEST(Generator, ExplanationsVaryWithinAFamily) {
  std::map<std::string, std::set<std::string>> leads;
  bool has_template = false;
  for (const auto& r : paper()) {
    const std::string& e = r.triplet.explanation;
    leads[r.triplet.extra.at("failure_type").get<std::string>()].insert(e.substr(0, 12));
    has_template =
        has_template || (e.rfind("The robot failed to complete ", 0) == 0 &&
                         e.find(" because it was unable to perform ") != std::string::npos &&
                         e.find(" at 0") != std::string::npos);
  }
  for (const auto& [family, set] : leads) EXPECT_GE(set.size(), 5u) << family;
  EXPECT_TRUE(has_template) << "the paper's refinement template is one of the phrasings";
}

TEST(Generator, AllTaskTypesAndEpisodes) {
  auto recs = run(5, 200, "all-tasks.json");
  std::set<std::string> types;
  for (const auto& r : recs) types.insert(r.task->task_type);
  EXPECT_EQ(types.size(), 10u);
  Json ep = episode_json(recs[0]);
  const auto& t = recs[0].triplet;
  EXPECT_EQ(ep.at("task_id"), t.task_id);
  ASSERT_EQ(ep.at("observations").size(), recs[0].injection.episode.steps.size());
  EXPECT_EQ(ep.at("failure_step").get<int>(), recs[0].injection.episode.failure_step);
  const Json& g = ep.at("observations").back().at("graph");
  EXPECT_FALSE(g.at("nodes").empty());
  EXPECT_FALSE(g.at("edges").empty());
  EXPECT_TRUE(g.at("edges")[0].contains("relation"));
  EXPECT_EQ(ep.at("explanation"), t.explanation);
}

// continue_after_failure: the episode goes on after the failure, so that explain's
// key-frame search has later steps; the steps up to the failure and the failure step itself
// are those of the record, and without the option nothing changes.
TEST(Generator, EpisodesContinueAfterTheFailureWhenAsked) {
  auto recs = run(5, 60, "all-tasks.json");
  int longer = 0;
  for (const auto& r : recs) {
    const Episode& run = r.injection.episode;
    Json plain = episode_json(r);
    Json cont = episode_json(r, true);
    EXPECT_EQ(plain, episode_json(r, false));
    ASSERT_EQ(plain.at("observations").size(), run.steps.size());
    EXPECT_EQ(cont.at("failure_step"), plain.at("failure_step"));
    const size_t n = run.plan.size();
    ASSERT_EQ(cont.at("observations").size(), run.failure_step < 0 ? run.steps.size() : n);
    for (size_t k = 0; k < run.steps.size(); ++k) {
      EXPECT_EQ(cont["observations"][k], plain["observations"][k]) << k;
      EXPECT_EQ(cont["plan"][k], plain["plan"][k]) << k;
    }
    for (size_t k = run.steps.size(); k < n; ++k) {
      EXPECT_TRUE(cont["plan"][k].at("executed").get<bool>());
      EXPECT_TRUE(cont["plan"][k].contains("ok"));
      EXPECT_EQ(cont["observations"][k].at("time"), cont["plan"][k].at("time")) << k;
    }
    if (run.steps.size() < n) ++longer;
  }
  EXPECT_GT(longer, 0) << "no record failed before its last step";
  GeneratorConfig c =
      parse_generator_config(Json{{"count", 3}, {"continue_after_failure", true}}, "test", ".");
  EXPECT_TRUE(c.continue_after_failure);
  EXPECT_THROW(parse_generator_config(Json{{"continue_after_failure", "yes"}}, "test", "."),
               UserError);
}

TEST(Generator, SeedEpisodesFromRoboFail) {
  auto rf = read_triplets_json((testing::coexp_dir() / "RoboFail_generated.json").string());
  SeedPool pool = build_seed_pool(rf);
  EXPECT_FALSE(pool.plans["makeCoffee"].empty());
  EXPECT_FALSE(pool.sentences["heatPotato"].empty());
  auto recs = run(3, 120, "paper-cf.json", &pool);
  int seeded = 0;
  for (const auto& r : recs) seeded += r.scene_variant.rfind("seed:", 0) == 0;
  EXPECT_GT(seeded, 0);
}

TEST(Generator, ConfigErrors) {
  auto err = [](const std::string& text) {
    try {
      parse_generator_config(Json::parse(text), "cfg.json", ".");
    } catch (const UserError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(err(R"({"count": 0})").find("\"count\" must be >= 1"), std::string::npos);
  EXPECT_NE(err(R"({"family_weights": {"exploded_e": 1}})").find("unknown key \"exploded_e\""),
            std::string::npos);
  EXPECT_NE(err(R"({"family_weights": {"dropped_ee": 1}})")
                .find("unknown key \"dropped_ee\"; did you mean \"dropped_e\"?"),
            std::string::npos);
  EXPECT_NE(err(R"({"cout": 5})").find("unknown key \"cout\"; did you mean \"count\"?"),
            std::string::npos);
  EXPECT_NE(err(R"({"plan_style": "shouty"})").find("plan_style"), std::string::npos);
  EXPECT_NE(err(R"({"colour": 1})").find("unknown key \"colour\""), std::string::npos);
  EXPECT_NE(err(R"({"observation": {"gripper_sentence": "sometimes"}})")
                .find("\"gripper_sentence\" must be \"always\" or \"relevant\", got \"sometimes\""),
            std::string::npos);
  EXPECT_NE(err(R"({"observation": {"wrong_order_scene": "dreamt"}})")
                .find("\"wrong_order_scene\" must be \"simulated\" or \"intended\", got "
                      "\"dreamt\""),
            std::string::npos);
  EXPECT_NE(err(R"({"injection": {"blocking_puts": "no"}})").find("blocking_puts"),
            std::string::npos);
  EXPECT_NE(err(R"({"observation": {"dropped_on_floor_share": 1.5}})")
                .find("\"dropped_on_floor_share\" must be in [0, 1]"),
            std::string::npos);
}

// Extra task folders join the library; excluded task types are never
// drawn, and contradictory or unknown exclusions are errors.
TEST(Generator, ExtraTaskFoldersAndExcludedTaskTypes) {
  GeneratorConfig c = read_generator_config(config_path("seen-plus-new.json"));
  ASSERT_EQ(c.extra_tasks_dirs.size(), 1u);
  std::vector<TaskSpec> lib = read_generator_library(c);
  EXPECT_GE(lib.size(), 30u);
  std::vector<const TaskSpec*> tasks = selected_tasks(c, lib);
  EXPECT_EQ(tasks.size(), lib.size() - 3);
  for (const TaskSpec* t : tasks) {
    for (const char* unseen : {"make salad", "warm water", "store egg"}) EXPECT_NE(t->name, unseen);
  }
  c.count = 150;
  GenerationReport rep;
  std::set<std::string> types;
  for (const auto& r : generate(c, lib, nullptr, &rep)) {
    types.insert(r.task->name);
    EXPECT_NE(r.task->name, "make salad");
  }
  EXPECT_EQ(rep.generated, 150);
  EXPECT_GE(types.size(), 25u);  // old and new task types alike

  auto error_of = [&](const GeneratorConfig& config) {
    return testing::user_error_of([&] { selected_tasks(config, lib); });
  };
  GeneratorConfig both = c;
  both.tasks = {"boil water", "make salad"};
  EXPECT_NE(error_of(both).find("both \"tasks\" and \"exclude_task_types\""), std::string::npos);
  GeneratorConfig unknown = c;
  unknown.exclude_task_types = {"juggle eggs"};
  EXPECT_NE(error_of(unknown).find("\"juggle eggs\" is not in the task library"),
            std::string::npos);
  GeneratorConfig nothing = c;
  nothing.tasks.clear();
  nothing.exclude_task_types.clear();
  for (const TaskSpec& t : lib) nothing.exclude_task_types.push_back(t.task_type);
  EXPECT_NE(error_of(nothing).find("leaves no task"), std::string::npos);
  // The same folder twice: every task collides.
  GeneratorConfig twice = c;
  twice.extra_tasks_dirs.push_back(c.extra_tasks_dirs[0]);
  EXPECT_NE(testing::user_error_of([&] {
              read_generator_library(twice);
            }).find("is already in the library"),
            std::string::npos);
}

// Left/right/beside sentences without "is", as a quarter of the authors' are; the
// sentence's facts are the same, and nothing else changes.
TEST(Generator, ShortSpatialPhrasing) {
  GeneratorConfig c = read_generator_config(config_path("paper-cf.json"));
  c.count = 120;
  c.observation.short_spatial_phrasing = 1.0;
  GenerationReport rep;
  int short_forms = 0;
  for (const GeneratedRecord& r : generate(c, library(), nullptr, &rep)) {
    for (const ObservationItem& item : r.observation) {
      const std::string& s = item.sentence;
      EXPECT_EQ(s.find(" is on the left of "), std::string::npos) << s;
      EXPECT_EQ(s.find(" is on the right of "), std::string::npos) << s;
      EXPECT_EQ(s.find(" is beside "), std::string::npos) << s;
      bool spatial = s.find(" on the left of ") != std::string::npos ||
                     s.find(" on the right of ") != std::string::npos ||
                     s.find(" beside ") != std::string::npos;
      if (!spatial) continue;
      ++short_forms;
      // It reads back into the facts it was rendered from.
      auto parsed = parse_observation_sentence(s);
      ASSERT_TRUE(parsed.has_value()) << s;
      EXPECT_EQ(parsed->facts, item.facts) << s;
    }
  }
  EXPECT_GT(short_forms, 20);
  EXPECT_EQ(rep.generated, 120);
}

// Appliances the plan never touches may start open or on, as in the authors' scenes;
// what the plan uses keeps the task file's state (every plan still reaches its goal).
TEST(Generator, BackgroundStates) {
  GeneratorConfig c = read_generator_config(config_path("paper-cf.json"));
  c.count = 80;
  c.background_state_share = 1.0;
  GenerationReport rep;
  int open_fridge = 0;
  for (const GeneratedRecord& r : generate(c, library(), nullptr, &rep)) {
    for (const ObservationItem& item : r.observation)
      open_fridge += item.sentence == "fridge (open)";
    // The plan's own appliances start as the task file has them.
    const Scene& start = r.injection.episode.initial;
    const TaskVariant* variant = nullptr;
    for (const TaskVariant& v : r.task->variants) {
      if (v.id == r.scene_variant) variant = &v;
    }
    ASSERT_NE(variant, nullptr) << r.scene_variant;
    for (const EpisodeStep& step : r.injection.episode.steps) {
      for (const std::string& id : action_objects(step.resolved)) {
        const Object* now = start.find(id);
        const Object* was = variant->scene.find(id);
        if (now && was && now->type && now->type->fixed()) {
          EXPECT_EQ(now->state.open, was->state.open) << id;
          EXPECT_EQ(now->state.on, was->state.on) << id;
        }
      }
    }
  }
  EXPECT_EQ(rep.generated, 80);
  EXPECT_GT(open_fridge, 0);
}

// The missing family may be restricted to the actions the authors claim missing (a
// pick-up before a put, 43 of their 44 records).
TEST(Generator, MissingActionsRestrictTheClaim) {
  GeneratorConfig c = read_generator_config(config_path("paper-cf.json"));
  c.count = 60;
  c.family_weights = {{"missing_e", 1}, {"missing_c", 1}};
  c.injection.missing_actions = {"pick_up"};
  GenerationReport rep;
  auto records = generate(c, library(), nullptr, &rep);
  EXPECT_EQ(rep.generated, 60);
  for (const GeneratedRecord& r : records) {
    ASSERT_EQ(r.injection.claim.pred, Pred::kMissingBefore);
    EXPECT_EQ(r.injection.claim.actions[0].kind, ActionKind::kPickUp) << r.triplet.explanation;
  }
  EXPECT_NE(testing::user_error_of([] {
              parse_generator_config(
                  Json::parse(R"({"injection": {"missing_actions": ["teleport"]}})"), "cfg.json",
                  ".");
            }).find("\"teleport\" is not a REFLECT action name"),
            std::string::npos);
}

// With swap_unrelated, wrong order also reverses actions on different objects.
TEST(Generator, SwapUnrelatedReversesActionsOnDifferentObjects) {
  GeneratorConfig c = read_generator_config(config_path("paper-cf.json"));
  c.count = 80;
  c.family_weights = {{"wrong_order_e", 1}, {"wrong_order_c", 1}};
  auto unrelated = [&] {
    GenerationReport rep;
    int n = 0;
    for (const GeneratedRecord& r : generate(c, library(), nullptr, &rep)) {
      const auto& a = r.injection.claim.actions;
      std::set<std::string> x;
      for (const auto& id : action_objects(a[0])) x.insert(id);
      bool shared = false;
      for (const auto& id : action_objects(a[1])) shared = shared || x.count(id);
      n += !shared;
    }
    EXPECT_EQ(rep.generated, 80);
    return n;
  };
  EXPECT_EQ(unrelated(), 0);
  c.injection.swap_unrelated = true;
  EXPECT_GT(unrelated(), 0);
}

// Wrong-order observations as the authors' show them (the attempted step's effect, the
// gripper said at pick-ups only), and blocking of pick-ups only; every pair still reads back to
// the label the generator gave it.
TEST(Generator, WrongOrderIntendedSceneAndPickUpOnlyBlocking) {
  GeneratorConfig c = read_generator_config(config_path("paper-cf.json"));
  c.count = 60;
  c.family_weights = {
      {"wrong_order_e", 1}, {"wrong_order_c", 1}, {"blocking_e", 1}, {"blocking_c", 1}};
  // Generates once per setting; every pair must read back to the label the generator gave it.
  auto make = [&](bool intended) {
    GenerationReport rep;
    std::vector<Triplet> out;
    for (const GeneratedRecord& r : generate(c, library(), nullptr, &rep)) {
      for (const PairRecord& p : triplet_pairs(r.triplet)) {
        RuleCheck back = check_pair(p);
        EXPECT_TRUE(back.label.has_value()) << p.premise << " | " << p.hypothesis;
        if (!back.label) continue;
        EXPECT_EQ(to_string(*back.label), p.label)
            << p.premise << " | " << p.hypothesis << " (intended: " << intended << ")";
      }
      out.push_back(r.triplet);
    }
    EXPECT_EQ(rep.generated, c.count);
    return out;
  };
  // Records of `family` whose action starts with `action_prefix` and whose observation has a
  // sentence containing `sentence_part`.
  auto count = [](const std::vector<Triplet>& records, const std::string& family,
                  const std::string& sentence_part, const std::string& action_prefix) {
    int n = 0;
    for (const Triplet& t : records) {
      if (t.task_id.find("autogen_" + family) == std::string::npos) continue;
      if (t.action.rfind(action_prefix, 0) != 0) continue;
      bool has = false;
      for (const auto& o : t.observation) has = has || o.find(sentence_part) != std::string::npos;
      n += has;
    }
    return n;
  };
  // As it ran: a failed wrong-order step leaves the gripper empty, and that is said.
  const std::vector<Triplet> simulated = make(false);
  EXPECT_GT(count(simulated, "wrong_order", "nothing is inside robot gripper", ""), 0);
  EXPECT_GT(count(simulated, "blocking", "", "put"), 0);
  c.observation.wrong_order_scene = "intended";
  c.injection.blocking_puts = false;
  const std::vector<Triplet> intended = make(true);
  EXPECT_EQ(count(intended, "wrong_order", "nothing is inside robot gripper", ""), 0);
  EXPECT_EQ(count(intended, "wrong_order", "robot gripper", "turn"), 0);
  EXPECT_GT(count(intended, "wrong_order", "is inside robot gripper", "pick up"), 0);
  EXPECT_EQ(count(intended, "blocking", "", "put"), 0);
  EXPECT_GT(count(intended, "blocking", "", "pick up"), 0);
}

// A request beyond what a plain config can make comes back short with the largest
// count whose family quotas fit what was made, and that count can be made.
TEST(Generator, ARequestBeyondTheSpaceSaysWhatFits) {
  GeneratorConfig c = read_generator_config(config_path("paper-cf.json"));
  c.tasks = {"boil water"};
  c.extra_objects = 0;
  c.max_attempts = 5;  // a cell gives up soon: the test stays fast
  c.count = 1500;
  GenerationReport rep;
  auto out = generate(c, library(), nullptr, &rep);
  ASSERT_LT(rep.generated, c.count);
  EXPECT_EQ(static_cast<int>(out.size()), rep.generated);
  EXPECT_GT(rep.space_estimate, 0);
  EXPECT_LE(rep.space_estimate, rep.generated);
  EXPECT_NE(rep.space_note.find(" of "), std::string::npos) << rep.space_note;
  c.count = rep.space_estimate;
  c.max_attempts = 400;
  GenerationReport fits;
  generate(c, library(), nullptr, &fits);
  EXPECT_EQ(fits.generated, c.count) << fits.space_note;
  EXPECT_EQ(fits.space_estimate, -1);
}

// Contrast pairs (contrast_share): a _c record made beside an _e record from the same world,
// step and claim, so that their labels turn on the evidence alone; the quotas, the read-back
// labels and the uniqueness of every other pair hold as without.
TEST(Generator, ContrastPartnersShareTheWorldStepAndClaim) {
  GeneratorConfig c = read_generator_config(config_path("paper-cf.json"));
  c.count = 120;
  c.authors_phrasing_share = 0.9;
  GenerationReport plain_rep;
  const auto plain = triplets_of(generate(c, library(), nullptr, &plain_rep));
  c.contrast_share = 1.0;
  GenerationReport rep;
  const auto records = generate(c, library(), nullptr, &rep);
  const auto ts = triplets_of(records);
  ASSERT_EQ(rep.generated, c.count);
  EXPECT_EQ(family_labels(ts), family_labels(plain));  // same quotas, same labels per cell
  std::map<std::string, const Triplet*> by_id;
  for (const Triplet& t : ts) by_id[t.task_id] = &t;
  std::map<std::string, int> partners;  // family → _c records with a partner
  int c_records = 0;
  // (premise, hypothesis) → the records holding it.
  std::map<std::pair<std::string, std::string>, std::vector<const Triplet*>> holders;
  for (const Triplet& t : ts) {
    for (const PairRecord& p : triplet_pairs(t)) {
      RuleCheck back = check_pair(p);
      ASSERT_TRUE(back.label.has_value()) << p.premise << " | " << p.hypothesis;
      EXPECT_EQ(to_string(*back.label), p.label) << p.premise << " | " << p.hypothesis;
      holders[{p.premise, p.hypothesis}].push_back(&t);
    }
  }
  // Only a partner's plan pair may repeat: its own _e record's, with the same label.
  int repeats = 0;
  for (const auto& [pair, held] : holders) {
    if (held.size() == 1) continue;
    ++repeats;
    ASSERT_EQ(held.size(), 2u) << pair.first << " | " << pair.second;
    const Triplet* partner = held[0]->extra.contains("contrast_of") ? held[0] : held[1];
    const Triplet* e = partner == held[0] ? held[1] : held[0];
    ASSERT_TRUE(partner->extra.contains("contrast_of")) << pair.first << " | " << pair.second;
    EXPECT_EQ(partner->extra.at("contrast_of"), e->task_id);
    EXPECT_EQ(partner->l_plan_exp, e->l_plan_exp);
    EXPECT_EQ(pair.first.rfind("To ", 0), 0u) << "not a plan pair: " << pair.first;
  }
  EXPECT_GT(repeats, 0);
  for (const Triplet& t : ts) {
    const std::string family = t.extra.at("failure_type").get<std::string>();
    if (t.extra.at("variant") == "c") ++c_records;
    if (!t.extra.contains("contrast_of")) continue;
    EXPECT_EQ(t.extra.at("variant"), "c") << t.task_id;
    ASSERT_EQ(by_id.count(t.extra.at("contrast_of").get<std::string>()), 1u) << t.task_id;
    const Triplet& e = *by_id.at(t.extra.at("contrast_of").get<std::string>());
    EXPECT_EQ(e.extra.at("variant"), "e");
    EXPECT_EQ(e.extra.at("failure_type"), t.extra.at("failure_type"));
    EXPECT_EQ(e.task_id.substr(0, e.task_id.find('-')), t.task_id.substr(0, t.task_id.find('-')));
    EXPECT_EQ(e.label, "E");
    EXPECT_EQ(t.label, "C");
    if (family == "wrong_order") {
      // The same swapped plan; the claim (and so the explanation) reversed.
      EXPECT_EQ(e.plan_until_failure, t.plan_until_failure);
      EXPECT_NE(e.explanation, t.explanation);
    } else {
      // The same claim in the same words; the run fails for another reason.
      EXPECT_EQ(e.explanation, t.explanation) << t.task_id;
      EXPECT_EQ(e.extra.at("propositions").at("explanation"),
                t.extra.at("propositions").at("explanation"));
      EXPECT_NE(e.extra.at("cause"), t.extra.at("cause"));
      if (family != "missing") EXPECT_EQ(e.plan_until_failure, t.plan_until_failure);
      EXPECT_NE(e.observation, t.observation);
    }
    partners[family]++;
  }
  // Every family gets partners, and most _c records are one.
  EXPECT_EQ(partners.size(), 5u);
  int all = 0;
  for (const auto& [family, n] : partners) all += n;
  EXPECT_GE(all * 10, c_records * 8) << all << " of " << c_records;
  // contrast_share 0 makes none, and the plain generator's output is as before.
  for (const Triplet& t : plain) EXPECT_FALSE(t.extra.contains("contrast_of"));
  // A "scale" config refuses the setting.
  EXPECT_THROW(parse_generator_config(Json{{"contrast_share", 0.5}, {"scale", Json::object()}},
                                      "cfg.json", "."),
               UserError);
  EXPECT_THROW(parse_generator_config(Json{{"contrast_share", 1.5}}, "cfg.json", "."), UserError);
}

}  // namespace
}  // namespace cohex::generator
