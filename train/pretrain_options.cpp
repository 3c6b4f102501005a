#include "train/pretrain_options.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/file_util.h"
#include "data/pairs.h"

namespace cohex::train {

const EnumNames<PretrainObjectiveType> kPretrainObjectives = {{PretrainObjectiveType::kMlm, "mlm"},
                                                              {PretrainObjectiveType::kRtd, "rtd"}};

namespace {

void require_share(const JsonFields& f, const std::string& key, double value, bool allow_zero) {
  const bool ok = std::isfinite(value) && value <= 1.0 && (allow_zero ? value >= 0.0 : value > 0.0);
  if (!ok) {
    throw UserError(fmt::format("{}: key \"{}\" must be in {}0, 1] (got {})", f.where(), key,
                                allow_zero ? "[" : "(", value));
  }
}

FieldCheck<double> share(bool allow_zero) {
  return [allow_zero](const JsonFields& f, const std::string& key, const double& value) {
    require_share(f, key, value, allow_zero);
  };
}

const FieldTable<CorpusOptions>& corpus_table() {
  using C = CorpusOptions;
  static const FieldTable<C> table = [] {
    FieldTable<C> t;
    const FieldCheck<std::vector<std::string>> some =
        [](const JsonFields& f, const std::string& key, const std::vector<std::string>& files) {
          if (files.empty())
            throw UserError(f.where() + ": key \"" + key + "\" must name at least one file");
        };
    t.add("files", &C::files, "training corpus files (train/corpus.h formats), in order", some,
          /*required=*/true);
    t.add("val_files", &C::val_files, "validation corpus; empty = held out of files");
    t.add("val_fraction", &C::val_fraction,
          "without val_files: every round(1 / this)-th example of files is held out, in (0, 0.5]");
    t.add("max_val_examples", &C::max_val_examples, "validation examples kept at most");
    t.add("exclude_task_types", &C::exclude_task_types,
          "task types refused in pair files; default the paper's unseen three");
    return t;
  }();
  return table;
}

FieldTable<PretrainObjectiveOptions>::Field objective_type_field() {
  using O = PretrainObjectiveOptions;
  return {"type", "one of mlm, rtd",
          "mlm: masked language modelling (BERT's 80/10/10); rtd: DeBERTa-v3's replaced token "
          "detection",
          [](JsonFields& f, const Json&, O* o) -> FieldTable<O>::Deferred {
            std::string type = enum_name(kPretrainObjectives, o->type);
            f.get("type", &type);
            const std::optional<PretrainObjectiveType> value =
                enum_value(kPretrainObjectives, type);
            if (value) o->type = *value;
            if (o->type == PretrainObjectiveType::kRtd) {
              // DeBERTa's RTD task masks every chosen token (NGramMaskGenerator with keep_prob 0
              // and mask_prob 1): the generator's samples, not random ids, make the replacements.
              o->masking.replace_mask = 1.0;
              o->masking.replace_random = 0.0;
            }
            if (value) return {};
            return [&f, type] {
              throw UserError(fmt::format("{}: key \"type\" must be one of mlm, rtd (got \"{}\")",
                                          f.where(), type));
            };
          },
          [](const O& o, Json* out) { (*out)["type"] = enum_name(kPretrainObjectives, o.type); }};
}

const FieldTable<PretrainObjectiveOptions>& objective_table() {
  using O = PretrainObjectiveOptions;
  using Table = FieldTable<O>;
  static const Table table = [] {
    Table t;
    t.add_custom(objective_type_field());
    t.add_nested<double>(
        "mask_probability", [](auto& o) -> auto& { return o.masking.probability; },
        "share of tokens chosen for masking, in (0, 1]", share(/*allow_zero=*/false));
    t.add_nested<bool>(
        "whole_word", [](auto& o) -> auto& { return o.masking.whole_word; },
        "choose whole words (every piece of a chosen word)");
    t.add_nested<double>(
        "replace_mask", [](auto& o) -> auto& { return o.masking.replace_mask; },
        "share of chosen tokens replaced by [MASK] (rtd: 1)", share(/*allow_zero=*/true));
    t.add_nested<double>(
        "replace_random", [](auto& o) -> auto& { return o.masking.replace_random; },
        "share of chosen tokens replaced by a random token (rtd: 0)", share(/*allow_zero=*/true));
    t.add_custom({"rtd_weight", "number",
                  "rtd only: lambda of loss = MLM + lambda * RTD (ELECTRA's and DeBERTa-v3's 50)",
                  [](JsonFields& f, const Json&, O* o) -> Table::Deferred {
                    f.get("rtd_weight", &o->rtd_weight);
                    return {};
                  },
                  [](const O& o, Json* out) {
                    if (o.type == PretrainObjectiveType::kRtd) (*out)["rtd_weight"] = o.rtd_weight;
                  }});
    t.add_custom({"generator", "object",
                  "rtd only: config.json keys of the generator that differ from the "
                  "discriminator's; default half its layers",
                  [](JsonFields& f, const Json&, O* o) -> Table::Deferred {
                    o->generator = f.object("generator");
                    return {};
                  },
                  [](const O& o, Json* out) {
                    if (o.type == PretrainObjectiveType::kRtd) (*out)["generator"] = o.generator;
                  }});
    return t;
  }();
  return table;
}

void parse_corpus(const Json& j, const std::string& where, CorpusOptions* c) {
  corpus_table().read(j, where, c);
  if (c->val_files.empty()) {
    if (!(c->val_fraction > 0.0 && c->val_fraction <= 0.5)) {
      throw UserError(fmt::format(
          "{}: key \"val_fraction\" must be in (0, 0.5] when there are no val_files (got {})",
          where, c->val_fraction));
    }
  }
  if (c->max_val_examples < 1) {
    throw UserError(where + ": key \"max_val_examples\" must be >= 1");
  }
}

void parse_objective(const Json& j, const std::string& where, PretrainObjectiveOptions* o) {
  objective_table().read(j, where, o);
  if (o->masking.replace_mask + o->masking.replace_random > 1.0 + 1e-12) {
    throw UserError(where + ": replace_mask + replace_random must be at most 1");
  }
  if (!(o->rtd_weight > 0.0) || !std::isfinite(o->rtd_weight)) {
    throw UserError(where + ": key \"rtd_weight\" must be > 0");
  }
  if (o->type != PretrainObjectiveType::kRtd &&
      (j.contains("rtd_weight") || j.contains("generator"))) {
    throw UserError(where + ": keys \"rtd_weight\" and \"generator\" need type \"rtd\"");
  }
}

std::vector<std::string> resolve_files(const std::vector<std::string>& files,
                                       const std::string& where) {
  std::vector<std::string> out;
  for (const std::string& file : files) out.push_back(resolve_input_file(file, where));
  return out;
}

}  // namespace

PretrainConfig default_pretrain_config() {
  PretrainConfig c;
  c.model.max_length = 128;
  c.corpus.exclude_task_types = data::kPaperUnseenTaskTypes;
  c.train.epochs = 1;
  c.train.batch_size = 32;
  c.train.learning_rate = 5e-4;
  c.train.weight_decay = 0.01;
  c.train.label_smoothing = 0.0;
  c.train.select_best = SelectBest::kValLoss;
  return c;
}

PretrainConfig parse_pretrain_config(const Json& doc, const std::string& source) {
  PretrainConfig c = default_pretrain_config();
  JsonFields f(doc, source);
  parse_model_options(f.object("model"), source + ": model", &c.model);
  parse_corpus(f.object("corpus"), source + ": corpus", &c.corpus);
  // Absent sections are empty objects: every key keeps its default.
  parse_objective(f.object("objective"), source + ": objective", &c.objective);
  parse_train_options(f.object("train"), source + ": train", &c.train);
  f.require("output_dir", &c.output_dir);
  f.finish();
  if (c.output_dir.empty()) throw UserError(source + ": key \"output_dir\" must not be empty");
  if (c.train.label_smoothing != 0.0) {
    throw UserError(source +
                    ": train: key \"label_smoothing\" has no meaning in pre-training; "
                    "leave it out (0)");
  }
  if (c.train.select_best == SelectBest::kValMacroF1) {
    throw UserError(source +
                    ": train: key \"select_best\" must be val_loss or last in "
                    "pre-training (there is no macro-F1)");
  }
  if (c.model.max_length == 0) {
    throw UserError(source + ": model: key \"max_length\" must be > 0 in pre-training");
  }
  return c;
}

PretrainConfig load_pretrain_config(const std::string& path,
                                    const std::vector<std::string>& overrides) {
  Json doc = read_json_file(path);
  PretrainConfig c =
      parse_with_overrides(&doc, overrides, path, [&] { return parse_pretrain_config(doc, path); });
  c.corpus.files = resolve_files(c.corpus.files, path + ": corpus: key \"files\"");
  c.corpus.val_files = resolve_files(c.corpus.val_files, path + ": corpus: key \"val_files\"");
  resolve_model_paths(&c.model, path);
  return c;
}

Json to_json(const PretrainConfig& c) {
  Json j;
  j["model"] = to_json(c.model);
  j["corpus"] = corpus_table().write(c.corpus);
  j["objective"] = objective_table().write(c.objective);
  j["train"] = to_json(c.train);
  j["output_dir"] = c.output_dir;
  return j;
}

std::vector<ConfigSection> pretrain_config_reference() {
  const PretrainConfig defaults = default_pretrain_config();
  const ConfigKey output_dir{"output_dir", "string", "",
                             "where train_log.jsonl, checkpoints, best/, final/ go"};
  return {{"model", model_config_keys(defaults.model)},
          {"corpus", corpus_table().reference(defaults.corpus)},
          {"objective", objective_table().reference(defaults.objective)},
          {"train", train_config_keys(defaults.train)},
          {"", {output_dir}}};
}

}  // namespace cohex::train
