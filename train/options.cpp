#include "train/options.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/file_util.h"
#include "core/paths.h"
#include "model/auto.h"

namespace cohex::train {
namespace fs = std::filesystem;

const std::vector<std::string> kSchedulers = {"linear", "constant", "constant_with_warmup",
                                              "cosine"};
const std::vector<std::string> kSelectBest = {"val_macro_f1", "val_loss", "last"};

namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// Range checks: one line naming the section and the key.
template <typename T>
void check_at_least(const JsonFields& f, const char* key, T value, T low) {
  if (value < low) {
    throw KeyError(f.where(), key, fmt::format("key \"{}\"", key),
                   fmt::format(" must be >= {} (got {})", low, value));
  }
}

void check_open_unit(const JsonFields& f, const char* key, double value, bool allow_zero) {
  bool ok = std::isfinite(value) && value < 1.0 && (allow_zero ? value >= 0.0 : value > 0.0);
  if (!ok) {
    throw KeyError(f.where(), key, fmt::format("key \"{}\"", key),
                   fmt::format(" must be in {}0, 1) (got {})", allow_zero ? "[" : "(", value));
  }
}

void check_one_of(const JsonFields& f,
                  const char* key,
                  const std::string& value,
                  const std::vector<std::string>& valid) {
  if (std::find(valid.begin(), valid.end(), value) == valid.end()) {
    throw KeyError(f.where(), key, fmt::format("key \"{}\"", key),
                   fmt::format(" must be one of {} (got \"{}\")", join(valid), value));
  }
}

}  // namespace

void parse_model_options(const Json& j, const std::string& where, ModelOptions* m) {
  JsonFields f(j, where);
  f.require("init", &m->init);
  f.get("tokenizer", &m->tokenizer);
  double dropout = std::nan("");
  f.get("dropout", &dropout);
  if (!std::isnan(dropout)) {
    check_open_unit(f, "dropout", dropout, /*allow_zero=*/true);
    m->dropout = dropout;
  }
  m->max_length_given = j.contains("max_length");
  f.get("max_length", &m->max_length);
  f.finish();
  check_at_least(f, "max_length", m->max_length, 0);
  if (m->max_length > 0 && m->max_length < 4) {
    throw UserError(f.where() + ": key \"max_length\" must be 0 (no truncation) or >= 4 (got " +
                    std::to_string(m->max_length) + ")");
  }
  if (m->init.empty()) throw UserError(f.where() + ": key \"init\" must not be empty");
}

namespace {

void parse_data(const Json& j, const std::string& where, DataOptions* d) {
  JsonFields f(j, where);
  f.require("train", &d->train);
  f.require("val", &d->val);
  f.get("test", &d->test);
  if (j.is_object() && j.contains("unseen_task_types")) {
    std::vector<std::string> types;
    f.get("unseen_task_types", &types);
    d->unseen_task_types = types;
  }
  f.finish();
  if (d->train.empty()) throw UserError(f.where() + ": key \"train\" must not be empty");
  if (d->val.empty()) throw UserError(f.where() + ": key \"val\" must not be empty");
}

// eval_every is "epoch" or a positive step count (a JSON integer or a digit string, so that
// `--set train.eval_every=100` works either way).
EvalEvery parse_eval_every(const JsonFields& f, const Json& v) {
  EvalEvery e;
  auto bad = [&] {
    return UserError(f.where() +
                     ": key \"eval_every\" must be \"epoch\" or a positive number of steps (got " +
                     v.dump() + ")");
  };
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s == "epoch") return e;
    if (s.empty() || !std::all_of(s.begin(), s.end(), ::isdigit) || s.size() > 15) throw bad();
    e.epoch = false;
    e.steps = std::stoll(s);
  } else if (v.is_number_integer()) {
    e.epoch = false;
    e.steps = v.get<long long>();
  } else {
    throw bad();
  }
  if (e.steps <= 0) throw bad();
  return e;
}

}  // namespace

void parse_train_options(const Json& j, const std::string& where, TrainOptions* t) {
  JsonFields f(j, where);
  f.get("epochs", &t->epochs);
  f.get("batch_size", &t->batch_size);
  f.get("learning_rate", &t->learning_rate);
  f.get("weight_decay", &t->weight_decay);
  f.get("label_smoothing", &t->label_smoothing);
  f.get("warmup_steps", &t->warmup_steps);
  f.get("scheduler", &t->scheduler);
  f.get("adam_beta1", &t->adam_beta1);
  f.get("adam_beta2", &t->adam_beta2);
  f.get("adam_epsilon", &t->adam_epsilon);
  f.get("max_grad_norm", &t->max_grad_norm);
  f.get("shuffle", &t->shuffle);
  f.get("group_by_length", &t->group_by_length);
  f.get("seed", &t->seed);
  f.get("threads", &t->threads);
  f.get("bf16", &t->bf16);
  Json eval_every;
  f.get("eval_every", &eval_every);
  if (!eval_every.is_null()) t->eval_every = parse_eval_every(f, eval_every);
  f.get("select_best", &t->select_best);
  f.get("keep_checkpoints", &t->keep_checkpoints);
  f.get("dist_timeout_s", &t->dist_timeout_s);
  f.finish();

  check_at_least(f, "epochs", t->epochs, 1);
  check_at_least(f, "batch_size", t->batch_size, 1);
  if (!(t->learning_rate > 0.0) || !std::isfinite(t->learning_rate)) {
    throw UserError(
        fmt::format("{}: key \"learning_rate\" must be > 0 (got {})", f.where(), t->learning_rate));
  }
  check_at_least(f, "weight_decay", t->weight_decay, 0.0);
  check_open_unit(f, "label_smoothing", t->label_smoothing, /*allow_zero=*/true);
  check_at_least(f, "warmup_steps", t->warmup_steps, 0LL);
  check_one_of(f, "scheduler", t->scheduler, kSchedulers);
  check_open_unit(f, "adam_beta1", t->adam_beta1, /*allow_zero=*/true);
  check_open_unit(f, "adam_beta2", t->adam_beta2, /*allow_zero=*/true);
  if (!(t->adam_epsilon > 0.0)) {
    throw UserError(
        fmt::format("{}: key \"adam_epsilon\" must be > 0 (got {})", f.where(), t->adam_epsilon));
  }
  check_at_least(f, "max_grad_norm", t->max_grad_norm, 0.0);
  check_at_least(f, "seed", t->seed, 0LL);
  check_at_least(f, "threads", t->threads, 0);
  check_one_of(f, "select_best", t->select_best, kSelectBest);
  check_at_least(f, "keep_checkpoints", t->keep_checkpoints, 0);
  check_at_least(f, "dist_timeout_s", t->dist_timeout_s, 1.0);
}

namespace {

void require_file(const std::string& path, const std::string& where) {
  if (!fs::is_regular_file(path)) {
    throw UserError(where + ": file not found: " + path);
  }
}

}  // namespace

TrainConfig parse_train_config(const Json& doc, const std::string& source) {
  TrainConfig c;
  JsonFields f(doc, source);
  parse_model_options(f.object("model"), source + ": model", &c.model);
  parse_data(f.object("data"), source + ": data", &c.data);
  parse_train_options(f.object("train"), source + ": train", &c.train);
  f.require("output_dir", &c.output_dir);
  f.finish();
  if (c.output_dir.empty()) throw UserError(source + ": key \"output_dir\" must not be empty");
  return c;
}

std::string resolve_input_file(const std::string& path, const std::string& where) {
  const std::string p = resolve_coexp_path(path, where);
  require_file(p, where);
  // Absolute, so that run_info.json says exactly what was read and --resume from another
  // working directory still recognises the run.
  return fs::weakly_canonical(fs::absolute(p)).string();
}

void resolve_model_paths(ModelOptions* m, const std::string& source) {
  if (!fs::exists(m->init)) {
    throw UserError(source + ": model: key \"init\": no such model folder or file: " + m->init);
  }
  if (!m->tokenizer.empty() && !fs::is_directory(m->tokenizer)) {
    throw UserError(source + ": model: key \"tokenizer\": no such folder: " + m->tokenizer);
  }
  for (std::string* p : {&m->init, &m->tokenizer}) {
    if (!p->empty()) *p = fs::weakly_canonical(fs::absolute(*p)).string();
  }
}

void resolve_paths(TrainConfig* c, const std::string& source) {
  c->data.train = resolve_input_file(c->data.train, source + ": data: key \"train\"");
  c->data.val = resolve_input_file(c->data.val, source + ": data: key \"val\"");
  if (!c->data.test.empty()) {
    c->data.test = resolve_input_file(c->data.test, source + ": data: key \"test\"");
  }
  resolve_model_paths(&c->model, source);
  resolve_max_length(&c->model);
}

void resolve_max_length(ModelOptions* m) {
  if (m->max_length_given) return;
  // An architecture .json is its own config; a folder holds config.json (initialize_model names
  // a missing one).
  const fs::path init(m->init);
  const fs::path config = fs::is_regular_file(init) ? init : init / "config.json";
  if (!fs::is_regular_file(config)) return;
  const int64_t limit =
      model::max_input_length_of(read_json_file(config.string()), config.string());
  if (limit > 0 && (m->max_length == 0 || limit < m->max_length)) {
    m->max_length = static_cast<int>(limit);
  }
}

TrainConfig load_train_config(const std::string& path,
                              const std::vector<std::string>& overrides,
                              Json* resolved) {
  Json doc = read_json_file(path);
  TrainConfig c =
      parse_with_overrides(&doc, overrides, path, [&] { return parse_train_config(doc, path); });
  resolve_paths(&c, path);
  if (resolved) *resolved = doc;
  return c;
}

Json to_json(const TrainConfig& c) {
  Json j;
  j["model"] = to_json(c.model);
  j["data"]["train"] = c.data.train;
  j["data"]["val"] = c.data.val;
  j["data"]["test"] = c.data.test;
  // Written only when set, so that the resume key of runs made before the key existed holds.
  if (c.data.unseen_task_types) j["data"]["unseen_task_types"] = *c.data.unseen_task_types;
  j["train"] = to_json(c.train);
  j["output_dir"] = c.output_dir;
  return j;
}

Json to_json(const ModelOptions& m) {
  Json j;
  j["init"] = m.init;
  j["tokenizer"] = m.tokenizer;
  j["dropout"] = m.dropout ? Json(*m.dropout) : Json(nullptr);
  j["max_length"] = m.max_length;
  return j;
}

Json to_json(const TrainOptions& t) {
  Json jt;
  jt["epochs"] = t.epochs;
  jt["batch_size"] = t.batch_size;
  jt["learning_rate"] = t.learning_rate;
  jt["weight_decay"] = t.weight_decay;
  jt["label_smoothing"] = t.label_smoothing;
  jt["warmup_steps"] = t.warmup_steps;
  jt["scheduler"] = t.scheduler;
  jt["adam_beta1"] = t.adam_beta1;
  jt["adam_beta2"] = t.adam_beta2;
  jt["adam_epsilon"] = t.adam_epsilon;
  jt["max_grad_norm"] = t.max_grad_norm;
  jt["shuffle"] = t.shuffle;
  jt["group_by_length"] = t.group_by_length;
  jt["seed"] = t.seed;
  jt["threads"] = t.threads;
  jt["bf16"] = t.bf16;
  jt["eval_every"] = t.eval_every.epoch ? Json("epoch") : Json(t.eval_every.steps);
  jt["select_best"] = t.select_best;
  jt["keep_checkpoints"] = t.keep_checkpoints;
  jt["dist_timeout_s"] = t.dist_timeout_s;
  return jt;
}

}  // namespace cohex::train
