#include "pipeline/experiment_config.h"

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "core/paths.h"

namespace cohex::pipeline {
namespace fs = std::filesystem;

std::string resolve_data_path(const std::string& path, const std::string& dir) {
  if (path.empty()) return path;
  if (is_coexp_path(path)) return resolve_coexp_path(path);
  fs::path p(path);
  if (p.is_absolute() || dir.empty()) return p.string();
  return (fs::path(dir) / p).lexically_normal().string();
}

Json generated_config_json(const GeneratedDataConfig& g) {
  return {
      {"config", g.config}, {"seed", g.seed}, {"count", g.count}, {"allow_fewer", g.allow_fewer}};
}

void parse_generated_config(const Json& doc,
                            const std::string& source,
                            const std::string& dir,
                            GeneratedDataConfig* g) {
  JsonFields f(doc, source);
  f.get("config", &g->config);
  f.get("seed", &g->seed);
  f.get("count", &g->count);
  f.get("allow_fewer", &g->allow_fewer);
  f.finish();
  if (!g->config.empty()) g->config = resolve_data_path(g->config, dir);
  if (g->count < 0) throw UserError(source + ": count must be >= 0");
  if (g->config.empty() && (g->count != 0 || g->seed != -1)) {
    throw UserError(source + ": seed and count need a \"config\" (a generator config)");
  }
}

namespace {

// A rules or hybrid system: the rule checker (rules/rule_checker.h) reads the test pairs'
// text, so it takes no model and no data (`exclude` is train_data.exclude as written).
void check_rule_checker_system(const SystemConfig& s, const std::string& exclude) {
  if (!s.model.empty() || !s.architecture.empty() || !s.recipe.empty() || !s.set.empty() ||
      !s.train_data.is_identity() || !exclude.empty() || s.max_length != 0) {
    throw UserError(
        s.source + ": a " + mode_name(s.mode) +
        " system takes no \"model\", \"architecture\", \"recipe\", \"set\", "
        "\"train_data\" or \"max_length\" (it labels the test pairs by the "
        "paper's rules" +
        (s.mode == SystemMode::kHybrid ? std::string(", the fallback system the rest)") : ")"));
  }
}

// A zero-shot or fine-tune system: its checkpoint or architecture, recipe and training data
// checked, train_data.exclude (`exclude`, as written) parsed, and its paths resolved against
// `dir`.
void check_model_system(const std::string& exclude, const std::string& dir, SystemConfig* s) {
  const std::string& source = s->source;
  if (s->mode == SystemMode::kFineTune && s->recipe.empty()) {
    throw UserError(source +
                    ": a fine-tune system needs a \"recipe\" (e.g. configs/train/paper.json)");
  }
  if (s->model.empty() == s->architecture.empty()) {
    throw UserError(source +
                    ": a system needs exactly one of \"model\" (a checkpoint folder) "
                    "and \"architecture\" (a config to train from scratch)");
  }
  if (!s->architecture.empty()) {
    if (s->mode != SystemMode::kFineTune) {
      throw UserError(source + ": an \"architecture\" system must have mode fine-tune");
    }
    s->architecture = resolve_data_path(s->architecture, dir);
  }
  if (s->max_length < 0) throw UserError(source + ": key \"max_length\" must be >= 0");
  const std::optional<TrainExclusion> exclusion = parse_train_exclusion(exclude);
  if (!exclusion) {
    throw UserError(source + ": train_data.exclude must be robofail or counterfactual, got \"" +
                    exclude + "\"");
  }
  s->train_data.exclude = *exclusion;
  if (!(s->train_data.fraction > 0.0 && s->train_data.fraction <= 1.0)) {
    throw UserError(source + ": train_data.fraction must be in (0, 1]");
  }
  if (!s->recipe.empty()) s->recipe = resolve_data_path(s->recipe, dir);
  for (auto& a : s->train_data.add) a = resolve_data_path(a, dir);
}

}  // namespace

SystemConfig parse_system_config(const Json& doc,
                                 const std::string& source,
                                 const std::string& dir) {
  SystemConfig s;
  s.source = source;
  JsonFields f(doc, source);
  f.require("name", &s.name);
  f.get("hub_id", &s.hub_id);
  f.get("model", &s.model);
  f.get("architecture", &s.architecture);
  std::string mode;
  f.require("mode", &mode);
  f.get("recipe", &s.recipe);
  f.get("set", &s.set);
  f.get("max_length", &s.max_length);
  f.get("fallback", &s.fallback);
  f.get("free_text", &s.free_text);
  const Json& td = f.object("train_data");
  f.finish();
  JsonFields t(td, source + ": train_data");
  std::string exclude;  // parsed by check_model_system, after the checks that precede it
  t.get("exclude", &exclude);
  t.get("families", &s.train_data.families);
  t.get("fraction", &s.train_data.fraction);
  t.get("add", &s.train_data.add);
  t.get("add_generated", &s.train_data.add_generated);
  const Json& generate = t.object("generate");
  t.finish();
  parse_generated_config(generate, source + ": train_data.generate", dir, &s.train_data.generate);
  const std::optional<SystemMode> parsed = parse_experiment_mode(mode);
  if (!parsed) {
    throw UserError(source + ": key \"mode\" must be " + experiment_modes_text() + ", got \"" +
                    mode + "\"");
  }
  s.mode = *parsed;
  if ((s.mode == SystemMode::kHybrid) != !s.fallback.empty()) {
    throw UserError(source + (s.mode == SystemMode::kHybrid
                                  ? ": a hybrid system needs \"fallback\", the name of the "
                                    "model system whose predictions label what the rule checker "
                                    "cannot read"
                                  : ": \"fallback\" is for mode hybrid only"));
  }
  if (s.free_text && !uses_rule_checker(s.mode)) {
    throw UserError(source + ": \"free_text\" is for modes rules and hybrid only");
  }
  if (uses_rule_checker(s.mode)) {
    check_rule_checker_system(s, exclude);
  } else {
    check_model_system(exclude, dir, &s);
  }
  return s;
}

namespace {

// The experiment's "systems": each a file name (relative to the experiment file `path`, in
// `dir`) or an inline object.
std::vector<SystemConfig> parse_systems(const Json& systems,
                                        const std::string& path,
                                        const std::string& dir) {
  std::vector<SystemConfig> out;
  for (size_t i = 0; i < systems.size(); ++i) {
    const Json& s = systems[i];
    if (s.is_string()) {
      std::string file = resolve_data_path(s.get<std::string>(), dir);
      if (!fs::is_regular_file(file)) {
        // Named with the entry that names it: the file is the experiment's mistake.
        throw UserError(path + ": systems[" + std::to_string(i) + "]: " + file + ": no such file");
      }
      out.push_back(
          parse_system_config(read_json_file(file), file, fs::path(file).parent_path().string()));
    } else if (s.is_object()) {
      out.push_back(parse_system_config(s, path + ": systems[" + std::to_string(i) + "]", dir));
    } else {
      throw UserError(path + ": systems[" + std::to_string(i) + "] must be a file name or object");
    }
  }
  return out;
}

// What one system asks of the others or of the experiment: a hybrid's fallback is a model
// system listed before it; add_generated needs the experiment's "generate" section.
void check_systems_against_each_other(const ExperimentConfig& c, const std::string& path) {
  for (size_t i = 0; i < c.systems.size(); ++i) {
    const SystemConfig& s = c.systems[i];
    if (s.mode != SystemMode::kHybrid) continue;
    const auto fallback = std::find_if(c.systems.begin(), c.systems.begin() + i,
                                       [&](const SystemConfig& o) { return o.name == s.fallback; });
    if (fallback == c.systems.begin() + i ||
        (fallback->mode != SystemMode::kZeroShot && fallback->mode != SystemMode::kFineTune)) {
      throw UserError(s.source + ": \"fallback\": \"" + s.fallback +
                      "\" is not the name of a zero-shot or fine-tune system listed before this "
                      "one");
    }
  }
  for (const auto& s : c.systems) {
    if (s.train_data.add_generated && c.generate.config.empty()) {
      throw UserError(s.source +
                      ": train_data.add_generated needs the experiment's "
                      "\"generate\" section (" +
                      path + ")");
    }
  }
}

}  // namespace

ExperimentConfig load_experiment_config(const std::string& path) {
  Json doc = read_json_file(path);
  const std::string dir = fs::path(path).parent_path().string();
  ExperimentConfig c;
  JsonFields f(doc, path);
  f.require("name", &c.name);
  f.get("description", &c.description);
  f.get("seeds", &c.seeds);
  f.get("models_dir", &c.models_dir);
  f.get("output_dir", &c.output_dir);
  f.get("bootstrap_samples", &c.bootstrap_samples);
  if (doc.is_object() && doc.contains("unseen_task_types")) {
    throw UserError(path +
                    ": \"unseen_task_types\" is now \"data.unseen_task_types\", and is needed "
                    "only when the split folder does not record its held-out task types");
  }
  const Json& data = f.object("data");
  const Json& generate = f.object("generate");
  const Json& vocabulary = f.object("vocabulary");
  Json systems = Json::array();
  f.require("systems", &systems);
  f.finish();

  JsonFields d(data, path + ": data");
  d.get("split_dir", &c.data.split_dir);
  d.get("rf", &c.data.rf);
  d.get("cf", &c.data.cf);
  d.get("split_seed", &c.data.split_seed);
  if (data.is_object() && data.contains("unseen_task_types")) {
    std::vector<std::string> types;
    d.get("unseen_task_types", &types);
    c.data.unseen_task_types = types;
  }
  d.finish();
  parse_generated_config(generate, path + ": generate", dir, &c.generate);
  JsonFields v(vocabulary, path + ": vocabulary");
  v.get("size", &c.vocabulary.size);
  v.finish();
  if (c.vocabulary.size < 8) throw UserError(path + ": vocabulary.size must be at least 8");
  if (c.data.split_dir.empty() == (c.data.rf.empty() || c.data.cf.empty())) {
    throw UserError(path + ": data needs either split_dir or both rf and cf");
  }
  if (c.seeds.empty()) throw UserError(path + ": seeds must not be empty");
  if (c.bootstrap_samples < 0) throw UserError(path + ": bootstrap_samples must be >= 0");
  if (!systems.is_array() || systems.empty()) {
    throw UserError(path + ": systems must be a non-empty list of files or objects");
  }
  c.systems = parse_systems(systems, path, dir);
  // Paths in the data section are relative to the experiment file; coexp: ones stay as written
  // until the run (pipeline/experiment.cpp), so that an experiment parses without the data.
  for (std::string* p : {&c.data.split_dir, &c.data.rf, &c.data.cf}) {
    if (!is_coexp_path(*p)) *p = resolve_data_path(*p, dir);
  }
  check_systems_against_each_other(c, path);
  return c;
}

}  // namespace cohex::pipeline
