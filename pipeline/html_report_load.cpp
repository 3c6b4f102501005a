// Reading experiment and quickstart output folders back for `cohex report`. Every
// number on the page comes from a file a command wrote (report.json, predictions.jsonl,
// train_log.jsonl, run_info.json), so that the report says what the runs said, nothing more.

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <ctime>

#include "core/error.h"
#include "core/file_util.h"
#include "data/pairs.h"
#include "data/stats.h"
#include "eval/paper_numbers.h"
#include "pipeline/html_report.h"

namespace cohex::pipeline {
namespace fs = std::filesystem;

namespace {

// The string at `key` of an object, "" when absent or not a string.
std::string string_at(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_string()) return "";
  return j.at(key).get<std::string>();
}

// A run folder recorded in results.json: the same folder under `dir` when the experiment was
// moved or written with a relative --out (the recorded path is then relative to another cwd).
fs::path locate_run(const fs::path& dir, const std::string& recorded) {
  const size_t at = recorded.rfind("/runs/");
  if (at != std::string::npos) {
    const fs::path inside = dir / recorded.substr(at + 1);
    if (fs::is_directory(inside)) return inside;
  } else if (recorded.rfind("runs/", 0) == 0 && fs::is_directory(dir / recorded)) {
    return dir / recorded;
  }
  return recorded;
}

// Seconds since the epoch of an ISO-8601 UTC time ("2026-12-20T09:34:54Z"); -1 when unparsable.
double utc_seconds(const std::string& iso) {
  std::tm tm{};
  if (iso.size() < 19 || std::sscanf(iso.c_str(), "%d-%d-%dT%d:%d:%d", &tm.tm_year, &tm.tm_mon,
                                     &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec) != 6) {
    return -1.0;
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm));
}

double mtime_seconds(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return -1.0;
  return static_cast<double>(st.st_mtime);
}

// predictions.jsonl: the label of every test pair and, for a model, its probabilities.
void read_predictions(const fs::path& path, size_t n, ReportRun* run) {
  const std::string source = path.string();
  for_each_json_line(read_file(path), source, [&](const Json& line, const std::string& where) {
    if (run->predicted.size() >= n) {
      throw UserError(fmt::format("{}: extra prediction (the test split has {} pairs)", where, n));
    }
    const auto label = parse_coherence(string_at(line, "label"));
    if (!label) throw UserError(where + ": field \"label\" must be one of E, N, C");
    run->predicted.push_back(*label);
    std::optional<std::array<double, kNumCoherence>> probs;
    if (line.contains("probs")) {
      const Json& p = line.at("probs");
      if (!p.is_object()) throw UserError(where + ": field \"probs\" must be an object");
      std::array<double, kNumCoherence> v{};
      for (Coherence c : {Coherence::kC, Coherence::kE, Coherence::kN}) {
        const std::string key = to_string(c);
        if (!p.contains(key) || !p.at(key).is_number()) {
          throw UserError(where + ": field \"probs\" needs a number for " + key);
        }
        v[static_cast<int>(c)] = p.at(key).get<double>();
      }
      probs = v;
    }
    run->probs.push_back(probs);
  });
  if (run->predicted.size() != n) {
    throw UserError(fmt::format("{}: {} predictions but the test split has {} pairs", source,
                                run->predicted.size(), n));
  }
}

// Every numeric field of a log line but its position (step, epoch) as a scalar of `prefix`.
void add_scalars(const Json& line, const std::string& prefix, double step, ReportRun* run) {
  for (auto it = line.begin(); it != line.end(); ++it) {
    if (!it.value().is_number() || it.key() == "step" || it.key() == "epoch") continue;
    const std::string name = prefix + it.key();
    auto series = std::find_if(run->scalars.begin(), run->scalars.end(),
                               [&](const ScalarSeries& s) { return s.name == name; });
    if (series == run->scalars.end()) {
      run->scalars.push_back({name, {}});
      series = run->scalars.end() - 1;
    }
    series->points.push_back({step, it.value().get<double>()});
  }
}

// train/train_log.jsonl: training lines {step, loss, lr, examples_per_s, ...} and validation
// lines {eval: "val", step, macro_f1, ...}.
void read_train_log(const fs::path& path, ReportRun* run) {
  double throughput = 0.0;
  int with_throughput = 0;
  for_each_json_line(read_file(path), path.string(), [&](const Json& line, const std::string& w) {
    if (!line.contains("step") || !line.at("step").is_number()) {
      throw UserError(w + ": missing numeric field \"step\"");
    }
    const double step = line.at("step").get<double>();
    auto number = [&](const char* key) -> std::optional<double> {
      if (!line.contains(key) || !line.at(key).is_number()) return std::nullopt;
      return line.at(key).get<double>();
    };
    const bool validation = line.contains("eval");
    add_scalars(line, validation ? "val/" : "train/", step, run);
    if (validation) {
      if (auto f1 = number("macro_f1")) run->val_f1.push_back({step, *f1});
      return;
    }
    if (auto loss = number("loss")) run->loss.push_back({step, *loss});
    if (auto lr = number("lr")) run->lr.push_back({step, *lr});
    if (auto rate = number("examples_per_s")) {
      throughput += *rate;
      ++with_throughput;
    }
  });
  if (with_throughput > 0) run->examples_per_s = throughput / with_throughput;
}

// What a training folder (`cohex train` or `cohex pretrain` output) says about its run: the log,
// the resolved configuration, when it started and how long it took. Returns its run_info.json
// (an empty object when there is none).
Json read_training_output(const fs::path& train, ReportRun* run) {
  if (fs::exists(train / "train_log.jsonl")) read_train_log(train / "train_log.jsonl", run);
  if (!fs::exists(train / "run_info.json")) return Json::object();
  Json info = read_json_file((train / "run_info.json").string());
  run->train_config = info.value("config", Json());
  run->started_at = string_at(info, "started_at");
  const double start = utc_seconds(run->started_at);
  const double end = mtime_seconds(train / "metrics.json");
  if (start >= 0 && end >= start) run->train_seconds = end - start;
  return info;
}

// Everything one run folder holds: <run>/eval/report.json, predictions, the training log.
ReportRun read_run(const fs::path& dir, long long seed, size_t n_test) {
  ReportRun run;
  run.seed = seed;
  run.dir = dir.string();
  const fs::path report = dir / "eval" / "report.json";
  run.eval = eval::parse_report_json(read_json_file(report.string()), report.string());
  // A model's predictions are in eval/; the rule checker's beside it (`cohex rules` writes them).
  const fs::path predictions = fs::exists(dir / "eval" / "predictions.jsonl")
                                   ? dir / "eval" / "predictions.jsonl"
                                   : dir / "predictions.jsonl";
  read_predictions(predictions, n_test, &run);
  if (fs::exists(dir / "eval" / "run_info.json")) {
    const Json info = read_json_file((dir / "eval" / "run_info.json").string());
    run.eval_config = info.value("config", Json());
    run.started_at = string_at(info, "started_at");
  }
  read_training_output(dir / "train", &run);
  return run;
}

// The test pairs and what the error browser says about each. `training` lists the files whose
// pairs count as "in train" (the evaluation's `novel` reference).
std::vector<ReportPair> read_test_pairs(const std::string& test_file,
                                        const std::vector<std::string>& training,
                                        const std::vector<std::string>& unseen) {
  eval::PairKeys train_keys;
  for (const std::string& f : training) {
    if (f.empty() || !fs::exists(f)) continue;
    const eval::PairKeys k = eval::pair_keys(data::read_pairs_file(f));
    train_keys.insert(k.begin(), k.end());
  }
  std::vector<ReportPair> out;
  for (const PairRecord& p : read_pairs_tsv(test_file)) {
    ReportPair r;
    r.pair = p;
    const bool cf = eval::is_counterfactual_pair(p);
    r.source = cf ? "counterfactual" : "robofail";
    r.family = cf ? data::failure_family(p.task_id).value_or("") : "";
    r.in_train = train_keys.count({p.premise, p.hypothesis}) > 0;
    r.unseen = std::find(unseen.begin(), unseen.end(), p.task_type) != unseen.end();
    out.push_back(std::move(r));
  }
  return out;
}

// The training files the evaluation compared against (eval/run_info.json's "train"), so that
// "in train" means what `novel` means; the split's train.csv when no run recorded them.
std::vector<std::string> training_files(const std::vector<ReportSystem>& systems,
                                        const std::string& fallback) {
  for (const ReportSystem& s : systems) {
    for (const ReportRun& r : s.runs) {
      if (!r.eval_config.is_object() || !r.eval_config.contains("train")) continue;
      const Json& t = r.eval_config.at("train");
      if (t.is_string()) return {t.get<std::string>()};
      if (t.is_array()) {
        std::vector<std::string> files;
        for (const Json& f : t) {
          if (f.is_string()) files.push_back(f.get<std::string>());
        }
        return files;
      }
    }
  }
  return {fallback};
}

std::string first_existing(const std::vector<fs::path>& candidates, const std::string& what) {
  for (const fs::path& p : candidates) {
    if (!p.empty() && fs::exists(p)) return p.string();
  }
  std::string tried;
  for (const fs::path& p : candidates) tried += (tried.empty() ? "" : ", ") + p.string();
  throw UserError(what + " not found (looked for " + tried + ")");
}

ReportExperiment read_experiment(const fs::path& dir) {
  const fs::path results_path = dir / "results.json";
  const std::string where = results_path.string();
  const Json results = read_json_file(where);
  if (!results.is_object() || !results.contains("systems") || !results.at("systems").is_array()) {
    throw UserError(where + ": expected an object with a \"systems\" array");
  }
  ReportExperiment e;
  e.dir = dir.string();
  e.name = string_at(results, "name");
  e.description = string_at(results, "description");
  e.git_commit = string_at(results, "git_commit");
  e.cohex_version = string_at(results, "cohex_version");
  e.config = results.value("config", Json::object());
  if (results.contains("unseen_task_types") && results.at("unseen_task_types").is_object()) {
    const Json& u = results.at("unseen_task_types");
    if (u.contains("types") && u.at("types").is_array()) {
      for (const Json& t : u.at("types")) e.unseen_task_types.push_back(t.get<std::string>());
    }
    e.unseen_from = string_at(u, "from");
  }
  bool any_ran = false;
  for (const Json& js : results.at("systems")) {
    any_ran |= js.is_object() && !js.value("skipped", false) && js.value("runs", Json()).size() > 0;
  }
  // The split may have been written inside the experiment (rf/cf configs) or read from a
  // split folder; a moved experiment still finds its own data/. Nothing ran: no split needed.
  size_t n_test = 0;
  if (any_ran) {
    e.test_source = first_existing({string_at(results, "test"), dir / "data" / "test.csv"},
                                   where + ": field \"test\": the test split");
    n_test = read_pairs_tsv(e.test_source).size();
    e.test_set = e.test_source;
    e.paper_split = eval::is_paper_test_split(e.test_source);
  }
  for (size_t i = 0; i < results.at("systems").size(); ++i) {
    const Json& js = results.at("systems").at(i);
    const std::string at = fmt::format("{}: systems[{}]", where, i);
    if (!js.is_object()) throw UserError(at + ": expected an object");
    ReportSystem s;
    s.name = string_at(js, "name");
    const std::string mode = string_at(js, "mode");
    const std::optional<SystemMode> parsed = parse_experiment_mode(mode);
    if (!parsed) {
      throw UserError(fmt::format("{}: field \"mode\": expected {}, got \"{}\"", at,
                                  experiment_modes_text(), mode));
    }
    s.mode = *parsed;
    s.hub_id = string_at(js, "hub_id");
    s.skipped = js.value("skipped", false);
    s.skip_reason = string_at(js, "reason");
    if (js.contains("bootstrap_samples") && js.at("bootstrap_samples").is_number_integer()) {
      e.bootstrap_samples = js.at("bootstrap_samples").get<int>();
    }
    for (const Json& n : js.value("notes", Json::array())) s.notes.push_back(n.get<std::string>());
    if (!s.skipped) {
      const Json runs = js.value("runs", Json::array());
      const Json seeds = js.value("seeds", Json::array());
      if (!runs.is_array() || !seeds.is_array() || runs.size() != seeds.size()) {
        throw UserError(at + ": \"runs\" and \"seeds\" must be arrays of the same length");
      }
      for (size_t r = 0; r < runs.size(); ++r) {
        s.runs.push_back(read_run(locate_run(dir, runs.at(r).get<std::string>()),
                                  seeds.at(r).get<long long>(), n_test));
      }
    }
    e.systems.push_back(std::move(s));
  }
  if (any_ran) {
    e.test = read_test_pairs(e.test_source, training_files(e.systems, ""), e.unseen_task_types);
  }
  return e;
}

// A quickstart folder: one experiment per track (generated/, paper-split/), each with the
// from-scratch model's run and the majority-class baseline as its two rows.
std::vector<ReportExperiment> read_quickstart(const fs::path& dir) {
  const std::string where = (dir / "quickstart.json").string();
  const Json q = read_json_file(where);
  if (!q.is_object() || !q.contains("tracks") || !q.at("tracks").is_array()) {
    throw UserError(where + ": expected an object with a \"tracks\" array");
  }
  const Json resolved = q.value("resolved", Json::object());
  const Json config = resolved.value("config", Json::object());
  const Json info = fs::exists(dir / "run_info.json")
                        ? read_json_file((dir / "run_info.json").string())
                        : Json::object();
  std::vector<ReportExperiment> out;
  for (const Json& t : q.at("tracks")) {
    const std::string track = string_at(t, "name");
    if (track.empty()) throw UserError(where + ": a track without a \"name\"");
    const fs::path tdir = dir / track;
    ReportExperiment e;
    e.dir = tdir.string();
    e.name = "quickstart / " + track;
    e.description = string_at(config, "description");
    e.git_commit = string_at(info, "git_commit");
    e.cohex_version = string_at(info, "cohex_version");
    e.config = resolved;
    for (const Json& u : config.value("unseen_task_types", Json::array())) {
      e.unseen_task_types.push_back(u.get<std::string>());
    }
    e.unseen_from = "the quickstart config";
    const fs::path report = tdir / "eval" / "report.json";
    // The paper-split track evaluates the authors' test.csv, recorded in eval/run_info.json.
    const Json eval_info = read_json_file((tdir / "eval" / "run_info.json").string());
    e.test_source = first_existing(
        {string_at(eval_info.value("config", Json::object()), "data"), tdir / "data" / "test.csv"},
        report.string() + ": the test split");
    const size_t n_test = read_pairs_tsv(e.test_source).size();
    e.test_set = track == "generated" ? "generated data" : e.test_source;
    e.paper_split = eval::is_paper_test_split(e.test_source);
    ReportSystem model;
    model.name = "quickstart (from scratch)";
    model.mode = SystemMode::kFineTune;
    long long seed = 0;
    if (fs::exists(tdir / "train" / "run_info.json")) {
      seed = read_json_file((tdir / "train" / "run_info.json").string()).value("seed", 0LL);
    }
    model.runs.push_back(read_run(tdir, seed, n_test));
    e.systems.push_back(std::move(model));
    const fs::path baseline_path = tdir / "baseline.json";
    if (fs::exists(baseline_path)) {
      const Json b = read_json_file(baseline_path.string());
      const auto label = parse_coherence(string_at(b, "label"));
      if (!label) throw UserError(baseline_path.string() + ": field \"label\" must be E, N or C");
      ReportSystem base;
      base.name = std::string("majority class (") + to_string(*label) + ")";
      base.mode = SystemMode::kBaseline;
      ReportRun run;
      run.dir = tdir.string();
      run.eval = eval::parse_report_json(b.value("report", Json::object()), baseline_path.string());
      run.predicted.assign(n_test, *label);
      run.probs.assign(n_test, std::nullopt);
      base.runs.push_back(std::move(run));
      e.systems.push_back(std::move(base));
    }
    const std::string train_csv = (tdir / "data" / "train.csv").string();
    e.test =
        read_test_pairs(e.test_source, training_files(e.systems, train_csv), e.unseen_task_types);
    out.push_back(std::move(e));
  }
  return out;
}

// One `cohex train` or `cohex pretrain` output folder: its log's scalars as the one run of one
// system; no test split, so no tables.
ReportExperiment read_training(const fs::path& dir) {
  ReportExperiment e;
  e.kind = ReportKind::kTraining;
  e.dir = dir.string();
  ReportSystem system;
  ReportRun run;
  run.dir = dir.string();
  const Json info = read_training_output(dir, &run);
  if (run.scalars.empty()) {
    throw UserError((dir / "train_log.jsonl").string() +
                    ": no logged step yet (the run has not finished its first optimiser step)");
  }
  run.seed = info.value("seed", 0LL);
  const Json& config = run.train_config;
  const bool pretrain = config.is_object() && config.contains("corpus");
  const fs::path normal = dir.lexically_normal();
  const std::string leaf =
      (normal.has_filename() ? normal : normal.parent_path()).filename().string();
  e.name = fmt::format("{} / {}", pretrain ? "pretrain" : "train", leaf);
  e.description =
      fmt::format("One `cohex {}` run: the scalars of its train_log.jsonl per optimiser step.",
                  pretrain ? "pretrain" : "train");
  e.git_commit = string_at(info, "git_commit");
  e.cohex_version = string_at(info, "cohex_version");
  e.config = config.is_null() ? Json::object() : config;
  system.name = pretrain ? "cohex pretrain" : "cohex train";
  system.mode = pretrain ? SystemMode::kPretrain : SystemMode::kFineTune;
  system.runs.push_back(std::move(run));
  e.systems.push_back(std::move(system));
  return e;
}

}  // namespace

std::vector<ReportExperiment> load_report_folder(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw UserError(dir.string() + ": not a folder");
  if (fs::exists(dir / "results.json")) return {read_experiment(dir)};
  if (fs::exists(dir / "quickstart.json")) return read_quickstart(dir);
  if (fs::exists(dir / "train_log.jsonl")) return {read_training(dir)};
  throw UserError(dir.string() +
                  ": neither an experiment folder (results.json), a quickstart folder "
                  "(quickstart.json) nor a training folder (train_log.jsonl); run `cohex "
                  "experiment`, `cohex quickstart`, `cohex train` or `cohex pretrain` first");
}

}  // namespace cohex::pipeline
