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

const EnumNames<ScheduleKind> kSchedulers = {
    {ScheduleKind::kLinear, "linear"},
    {ScheduleKind::kConstant, "constant"},
    {ScheduleKind::kConstantWithWarmup, "constant_with_warmup"},
    {ScheduleKind::kCosine, "cosine"}};
const EnumNames<SelectBest> kSelectBest = {{SelectBest::kValMacroF1, "val_macro_f1"},
                                           {SelectBest::kValLoss, "val_loss"},
                                           {SelectBest::kLast, "last"}};

namespace {

// Range checks: one line naming the section and the key.
template <typename T>
void check_at_least(const JsonFields& f, const std::string& key, T value, T low) {
  if (value < low) {
    throw KeyError(f.where(), key, fmt::format("key \"{}\"", key),
                   fmt::format(" must be >= {} (got {})", low, value));
  }
}

template <typename T>
FieldCheck<T> at_least(T low) {
  return [low](const JsonFields& f, const std::string& key, const T& value) {
    check_at_least(f, key, value, low);
  };
}

void check_open_unit(const JsonFields& f, const std::string& key, double value, bool allow_zero) {
  bool ok = std::isfinite(value) && value < 1.0 && (allow_zero ? value >= 0.0 : value > 0.0);
  if (!ok) {
    throw KeyError(f.where(), key, fmt::format("key \"{}\"", key),
                   fmt::format(" must be in {}0, 1) (got {})", allow_zero ? "[" : "(", value));
  }
}

// [0, 1): a probability that may be 0 but never 1.
const FieldCheck<double> kUnitShare =
    [](const JsonFields& f, const std::string& key, const double& value) {
      check_open_unit(f, key, value, /*allow_zero=*/true);
    };

// A UserError "WHERE: key "KEY" must be > 0 (got V)" unless `ok(value)`.
FieldCheck<double> positive(bool (*ok)(double)) {
  return [ok](const JsonFields& f, const std::string& key, const double& value) {
    if (!ok(value)) {
      throw UserError(fmt::format("{}: key \"{}\" must be > 0 (got {})", f.where(), key, value));
    }
  };
}

const FieldCheck<std::string> kNotEmpty =
    [](const JsonFields& f, const std::string& key, const std::string& value) {
      if (value.empty()) throw UserError(f.where() + ": key \"" + key + "\" must not be empty");
    };

const FieldTable<ModelOptions>& model_table() {
  using M = ModelOptions;
  static const FieldTable<M> table = [] {
    FieldTable<M> t;
    t.add("init", &M::init, "HF model folder, cohex checkpoint, or architecture .json", {},
          /*required=*/true);
    t.add("tokenizer", &M::tokenizer,
          "tokenizer folder for an architecture .json (\"\" = its folder)");
    t.add_custom({"dropout", "number or null",
                  "overrides hidden and attention dropout, in [0, 1); null keeps the config's",
                  [](JsonFields& f, const Json&, M* m) -> FieldTable<M>::Deferred {
                    double dropout = std::nan("");
                    f.get("dropout", &dropout);
                    if (!std::isnan(dropout)) {
                      check_open_unit(f, "dropout", dropout, /*allow_zero=*/true);
                      m->dropout = dropout;
                    }
                    return {};
                  },
                  [](const M& m, Json* out) {
                    (*out)["dropout"] = m.dropout ? Json(*m.dropout) : Json(nullptr);
                  }});
    t.add_custom({"max_length", "integer",
                  "truncation length of a pair, special tokens included; 0 = none (unset: 512, "
                  "lowered to the model's absolute positions)",
                  [](JsonFields& f, const Json& j, M* m) -> FieldTable<M>::Deferred {
                    m->max_length_given = j.contains("max_length");
                    f.get("max_length", &m->max_length);
                    return [&f, m] {
                      check_at_least(f, "max_length", m->max_length, 0);
                      if (m->max_length > 0 && m->max_length < 4) {
                        throw UserError(f.where() +
                                        ": key \"max_length\" must be 0 (no truncation) or >= 4 "
                                        "(got " +
                                        std::to_string(m->max_length) + ")");
                      }
                    };
                  },
                  [](const M& m, Json* out) { (*out)["max_length"] = m.max_length; }});
    return t;
  }();
  return table;
}

const FieldTable<DataOptions>& data_table() {
  using D = DataOptions;
  static const FieldTable<D> table = [] {
    FieldTable<D> t;
    t.add("train", &D::train, "training pairs (a split file of `cohex split`)", kNotEmpty,
          /*required=*/true);
    t.add("val", &D::val, "validation pairs (evaluation and best-checkpoint selection)", kNotEmpty,
          /*required=*/true);
    t.add("test", &D::test, "optional test pairs (\"\" = none), scored for metrics.json only");
    t.add_custom(
        {"unseen_task_types", "array of strings",
         "task types of the test scoring's unseen subset (Table IV); unset = the test file's "
         "split folder record, or the paper's three for the authors' files",
         [](JsonFields& f, const Json& j, D* d) -> FieldTable<D>::Deferred {
           if (j.is_object() && j.contains("unseen_task_types")) {
             std::vector<std::string> types;
             f.get("unseen_task_types", &types);
             d->unseen_task_types = types;
           }
           return {};
         },
         // Written only when set, so that the resume key of runs made before the key existed
         // holds.
         [](const D& d, Json* out) {
           if (d.unseen_task_types) (*out)["unseen_task_types"] = *d.unseen_task_types;
         }});
    return t;
  }();
  return table;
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

FieldTable<TrainOptions>::Field eval_every_field() {
  using T = TrainOptions;
  return {"eval_every", "\"epoch\" or integer",
          "validate and checkpoint at the end of every epoch, or every N optimiser steps (and "
          "after the last)",
          [](JsonFields& f, const Json&, T* t) -> FieldTable<T>::Deferred {
            Json eval_every;
            f.get("eval_every", &eval_every);
            if (!eval_every.is_null()) t->eval_every = parse_eval_every(f, eval_every);
            return {};
          },
          [](const T& t, Json* out) {
            (*out)["eval_every"] = t.eval_every.epoch ? Json("epoch") : Json(t.eval_every.steps);
          }};
}

void add_optimiser_fields(FieldTable<TrainOptions>* table) {
  using T = TrainOptions;
  FieldTable<T>& t = *table;
  t.add("epochs", &T::epochs, "passes over the training data", at_least(1));
  t.add("batch_size", &T::batch_size, "pairs per optimiser step", at_least(1));
  t.add("learning_rate", &T::learning_rate, "peak learning rate (after warm-up)",
        positive([](double v) { return v > 0.0 && std::isfinite(v); }));
  t.add("weight_decay", &T::weight_decay,
        "decoupled AdamW decay (paper 0.02; the authors' script 0.01)", at_least(0.0));
  t.add("label_smoothing", &T::label_smoothing, "epsilon spread evenly over the classes",
        kUnitShare);
  t.add("warmup_steps", &T::warmup_steps, "linear warm-up from 0 to learning_rate", at_least(0LL));
  t.add_enum("scheduler", &T::scheduler, &kSchedulers, "the learning-rate schedule after warm-up");
  t.add("adam_beta1", &T::adam_beta1, "Adam beta1", kUnitShare);
  t.add("adam_beta2", &T::adam_beta2, "Adam beta2", kUnitShare);
  t.add("adam_epsilon", &T::adam_epsilon, "Adam epsilon (added to sqrt(v), not bias-corrected)",
        positive([](double v) { return v > 0.0; }));
  t.add("max_grad_norm", &T::max_grad_norm, "total-norm clipping threshold; 0 = no clipping",
        at_least(0.0));
}

const FieldTable<TrainOptions>& train_table() {
  using T = TrainOptions;
  static const FieldTable<T> table = [] {
    FieldTable<T> t;
    add_optimiser_fields(&t);
    t.add("shuffle", &T::shuffle, "a seeded permutation per epoch; false = file order");
    t.add("group_by_length", &T::group_by_length,
          "batches of similar length (Hugging Face's group_by_length): less padding");
    t.add("seed", &T::seed, "seeds head initialisation, dropout and shuffling", at_least(0LL));
    t.add("threads", &T::threads, "LibTorch intra-op threads; 0 = keep the process's", at_least(0));
    t.add("bf16", &T::bf16,
          "bf16 autocast of the matmuls in every forward (Hugging Face's bf16=True on a CPU)");
    t.add_custom(eval_every_field());
    t.add_enum("select_best", &T::select_best, &kSelectBest,
               "which validation best/ keeps: highest macro-F1, lowest loss, or the last");
    t.add("keep_checkpoints", &T::keep_checkpoints,
          "newest checkpoint-<step>/ folders kept; 0 = all", at_least(0));
    t.add("dist_timeout_s", &T::dist_timeout_s,
          "distributed runs: how long a rendezvous or collective may wait for a rank",
          at_least(1.0));
    return t;
  }();
  return table;
}

}  // namespace

void parse_model_options(const Json& j, const std::string& where, ModelOptions* m) {
  model_table().read(j, where, m);
  if (m->init.empty()) throw UserError(where + ": key \"init\" must not be empty");
}

void parse_train_options(const Json& j, const std::string& where, TrainOptions* t) {
  train_table().read(j, where, t);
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
  data_table().read(f.object("data"), source + ": data", &c.data);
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
  j["data"] = data_table().write(c.data);
  j["train"] = to_json(c.train);
  j["output_dir"] = c.output_dir;
  return j;
}

Json to_json(const ModelOptions& m) { return model_table().write(m); }

Json to_json(const TrainOptions& t) { return train_table().write(t); }

std::vector<ConfigKey> model_config_keys(const ModelOptions& defaults) {
  return model_table().reference(defaults);
}

std::vector<ConfigKey> data_config_keys() { return data_table().reference(DataOptions{}); }

std::vector<ConfigKey> train_config_keys(const TrainOptions& defaults) {
  return train_table().reference(defaults);
}

std::vector<ConfigSection> train_config_reference() {
  const ConfigKey output_dir{"output_dir", "string", "",
                             "where train_log.jsonl, checkpoints, best/, final/ go"};
  return {{"model", model_config_keys(ModelOptions{})},
          {"data", data_config_keys()},
          {"train", train_config_keys(TrainOptions{})},
          {"", {output_dir}}};
}

}  // namespace cohex::train
