#include "train/pretrain_options.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/file_util.h"
#include "data/pairs.h"

namespace cohex::train {

const std::vector<std::string> kPretrainObjectives = {"mlm", "rtd"};

namespace {

void require_share(const JsonFields& f, const char* key, double value, bool allow_zero) {
  const bool ok = std::isfinite(value) && value <= 1.0 && (allow_zero ? value >= 0.0 : value > 0.0);
  if (!ok) {
    throw UserError(fmt::format("{}: key \"{}\" must be in {}0, 1] (got {})", f.where(), key,
                                allow_zero ? "[" : "(", value));
  }
}

void parse_corpus(const Json& j, const std::string& where, CorpusOptions* c) {
  JsonFields f(j, where);
  f.require("files", &c->files);
  f.get("val_files", &c->val_files);
  f.get("val_fraction", &c->val_fraction);
  f.get("max_val_examples", &c->max_val_examples);
  f.get("exclude_task_types", &c->exclude_task_types);
  f.finish();
  if (c->files.empty()) throw UserError(f.where() + ": key \"files\" must name at least one file");
  if (c->val_files.empty()) {
    if (!(c->val_fraction > 0.0 && c->val_fraction <= 0.5)) {
      throw UserError(fmt::format(
          "{}: key \"val_fraction\" must be in (0, 0.5] when there are no val_files (got {})",
          f.where(), c->val_fraction));
    }
  }
  if (c->max_val_examples < 1) {
    throw UserError(f.where() + ": key \"max_val_examples\" must be >= 1");
  }
}

void parse_objective(const Json& j, const std::string& where, PretrainObjectiveOptions* o) {
  JsonFields f(j, where);
  f.get("type", &o->type);
  if (o->type == "rtd") {
    // DeBERTa's RTD task masks every chosen token (NGramMaskGenerator with keep_prob 0 and
    // mask_prob 1): the generator's samples, not random ids, make the replacements.
    o->masking.replace_mask = 1.0;
    o->masking.replace_random = 0.0;
  }
  f.get("mask_probability", &o->masking.probability);
  f.get("whole_word", &o->masking.whole_word);
  f.get("replace_mask", &o->masking.replace_mask);
  f.get("replace_random", &o->masking.replace_random);
  f.get("rtd_weight", &o->rtd_weight);
  const Json& generator = f.object("generator");
  f.finish();
  if (std::find(kPretrainObjectives.begin(), kPretrainObjectives.end(), o->type) ==
      kPretrainObjectives.end()) {
    throw UserError(
        fmt::format("{}: key \"type\" must be one of mlm, rtd (got \"{}\")", f.where(), o->type));
  }
  require_share(f, "mask_probability", o->masking.probability, /*allow_zero=*/false);
  require_share(f, "replace_mask", o->masking.replace_mask, /*allow_zero=*/true);
  require_share(f, "replace_random", o->masking.replace_random, /*allow_zero=*/true);
  if (o->masking.replace_mask + o->masking.replace_random > 1.0 + 1e-12) {
    throw UserError(f.where() + ": replace_mask + replace_random must be at most 1");
  }
  if (!(o->rtd_weight > 0.0) || !std::isfinite(o->rtd_weight)) {
    throw UserError(f.where() + ": key \"rtd_weight\" must be > 0");
  }
  if (o->type != "rtd" && (j.contains("rtd_weight") || j.contains("generator"))) {
    throw UserError(f.where() + ": keys \"rtd_weight\" and \"generator\" need type \"rtd\"");
  }
  o->generator = generator;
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
  c.train.select_best = "val_loss";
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
  if (c.train.select_best == "val_macro_f1") {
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
  j["corpus"]["files"] = c.corpus.files;
  j["corpus"]["val_files"] = c.corpus.val_files;
  j["corpus"]["val_fraction"] = c.corpus.val_fraction;
  j["corpus"]["max_val_examples"] = c.corpus.max_val_examples;
  j["corpus"]["exclude_task_types"] = c.corpus.exclude_task_types;
  j["objective"]["type"] = c.objective.type;
  j["objective"]["mask_probability"] = c.objective.masking.probability;
  j["objective"]["whole_word"] = c.objective.masking.whole_word;
  j["objective"]["replace_mask"] = c.objective.masking.replace_mask;
  j["objective"]["replace_random"] = c.objective.masking.replace_random;
  if (c.objective.type == "rtd") {
    j["objective"]["rtd_weight"] = c.objective.rtd_weight;
    j["objective"]["generator"] = c.objective.generator;
  }
  j["train"] = to_json(c.train);
  j["output_dir"] = c.output_dir;
  return j;
}

}  // namespace cohex::train
