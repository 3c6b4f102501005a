// `cohex report`'s reading and writing on a small experiment folder written here:
// six test pairs, a fine-tuned system over two seeds with a training log, the rule checker and
// a skipped system. No model runs and no browser; html_report_integration_test.cpp opens a real
// experiment's page in Chromium.

#include "pipeline/html_report.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>

#include "core/error.h"
#include "core/file_util.h"
#include "eval/predictions_file.h"
#include "pipeline/aggregate.h"
#include "pipeline/html_report_script.h"
#include "tests/testing.h"
#include "tests/xml_check.h"

namespace cohex::pipeline {
namespace {
namespace fs = std::filesystem;

std::vector<PairRecord> test_pairs() {
  return {
      {"boilWater-1", "boil water", "plan", "plan text, with a comma", "it was \"hot\"", "C"},
      {"boilWater-1", "boil water", "observation", "obs <1>", "hyp & more", "E"},
      {"makeSalad-x-autogen_dropped_e", "make salad", "plan", "p3", "h3", "N"},
      {"makeSalad-x-autogen_dropped_e", "make salad", "observation", "p4", "h4", "E"},
      {"cookEgg-y-autogen_blocking_c", "cook egg", "plan", "p5", "h5", "C"},
      {"cookEgg-y-autogen_blocking_c", "cook egg", "observation", "p6", "h6", "N"},
  };
}

// Two of the six pairs occur in training: "in train", not `novel`.
std::vector<PairRecord> train_pairs() {
  std::vector<PairRecord> t = test_pairs();
  return {t[0], t[4], {"other", "water plant", "plan", "p9", "h9", "N"}};
}

// The first `n` of `pattern` repeated.
std::vector<Coherence> repeated(const std::vector<Coherence>& pattern, size_t n) {
  std::vector<Coherence> out;
  for (size_t i = 0; i < n; ++i) out.push_back(pattern[i % pattern.size()]);
  return out;
}

struct Fixture {
  fs::path dir;
  std::vector<PairRecord> test;
  std::vector<std::vector<Coherence>> seeds;
  std::vector<Coherence> rules;
  eval::EvalOptions options;
  std::vector<std::string> unseen;

  // The six pairs above as the test split; or the pairs of `test_file`, whose bytes are copied
  // as the split's test.csv, with the same predictions repeated over them.
  explicit Fixture(const fs::path& test_file = {},
                   std::vector<std::string> unseen_types = {"make salad"})
      : unseen(std::move(unseen_types)) {
    dir = testing::make_temp_dir("html-report") / "exp";
    if (test_file.empty()) {
      test = test_pairs();
      write_pairs_tsv((dir / "data" / "test.csv").string(), test);
    } else {
      test = read_pairs_tsv(test_file.string());
      fs::create_directories(dir / "data");
      fs::copy_file(test_file, dir / "data" / "test.csv");
    }
    seeds = {repeated({Coherence::kC, Coherence::kN, Coherence::kN, Coherence::kE, Coherence::kE,
                       Coherence::kN},
                      test.size()),
             repeated({Coherence::kC, Coherence::kE, Coherence::kN, Coherence::kN, Coherence::kC,
                       Coherence::kN},
                      test.size())};
    rules = repeated(
        {Coherence::kC, Coherence::kE, Coherence::kE, Coherence::kE, Coherence::kC, Coherence::kN},
        test.size());
    write_pairs_tsv((dir / "data" / "train.csv").string(), train_pairs());
    options.unseen_task_types = unseen;
    options.training_pairs = eval::pair_keys(train_pairs());
    OrderedJson systems = OrderedJson::array();
    OrderedJson runs = OrderedJson::array();
    for (size_t s = 0; s < seeds.size(); ++s) {
      const fs::path run = dir / "runs" / "model" / ("seed-" + std::to_string(s));
      std::vector<eval::PredictionRow> rows;
      for (Coherence c : seeds[s]) {
        eval::PredictionRow r;
        r.label = c;
        std::array<double, kNumCoherence> p{0.1, 0.1, 0.1};
        p[static_cast<int>(c)] = 0.8 - 0.1 * static_cast<double>(rows.size() % 6);
        r.probs = p;
        rows.push_back(r);
      }
      write_eval(run, seeds[s], eval::format_predictions_jsonl(test, rows));
      std::string log;
      for (int step = 1; step <= 4; ++step) {
        log += "{\"step\":" + std::to_string(step) + ",\"loss\":" + std::to_string(1.0 / step) +
               ",\"lr\":0.001,\"examples_per_s\":100}\n";
      }
      log += "{\"eval\":\"val\",\"step\":4,\"macro_f1\":0.5}\n";
      write_file_atomic(run / "train" / "train_log.jsonl", log);
      write_file_atomic(run / "train" / "run_info.json",
                        R"({"seed": 0, "config": {"train": {"seed": 0}}, )"
                        R"("started_at": "2026-01-01T00:00:00Z"})");
      write_file_atomic(run / "train" / "metrics.json", "{}");
      runs.push_back(run.string());
    }
    systems.push_back({{"name", "Model"},
                       {"mode", "fine-tune"},
                       {"seeds", {0, 1}},
                       {"runs", runs},
                       {"bootstrap_samples", 50}});
    std::vector<eval::PredictionRow> rows;
    for (Coherence c : rules) {
      eval::PredictionRow r;
      r.label = c;
      rows.push_back(r);
    }
    // The rule checker's predictions lie beside its eval/ folder, as `cohex experiment` puts them.
    const fs::path rules_run = dir / "runs" / "rules" / "rules";
    write_eval(rules_run, rules, "");
    write_file_atomic(rules_run / "predictions.jsonl", eval::format_predictions_jsonl(test, rows));
    systems.push_back(
        {{"name", "Rules"}, {"mode", "rules"}, {"seeds", {0}}, {"runs", {rules_run.string()}}});
    systems.push_back({{"name", "Absent"},
                       {"mode", "zero-shot"},
                       {"skipped", true},
                       {"reason", "checkpoint not found: download it"}});
    OrderedJson results = {{"name", "unit"},
                           {"description", "a & b"},
                           {"test", (dir / "data" / "test.csv").string()},
                           {"systems", systems},
                           {"unseen_task_types", {{"types", unseen}, {"from", "here"}}}};
    write_file_atomic(dir / "results.json", results.dump(2));
  }

  void write_eval(const fs::path& run,
                  const std::vector<Coherence>& predicted,
                  const std::string& predictions) {
    write_file_atomic(run / "eval" / "report.json",
                      eval::report_json(eval::evaluate(test, predicted, options)).dump());
    if (!predictions.empty()) write_file_atomic(run / "eval" / "predictions.jsonl", predictions);
    write_file_atomic(run / "eval" / "run_info.json",
                      R"({"config": {"train": [")" + (dir / "data" / "train.csv").string() +
                          R"("]}, "started_at": "2026-01-01T00:00:00Z"})");
  }
};

size_t count_of(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

TEST(HtmlReport, ReadsTheExperimentFolder) {
  Fixture f;
  const std::vector<ReportExperiment> e = load_report_folder(f.dir);
  ASSERT_EQ(e.size(), 1u);
  ASSERT_EQ(e[0].systems.size(), 3u);
  EXPECT_EQ(e[0].bootstrap_samples, 50);
  const ReportSystem& model = e[0].systems[0];
  ASSERT_EQ(model.runs.size(), 2u);
  EXPECT_EQ(model.runs[1].seed, 1);
  EXPECT_EQ(model.runs[1].predicted, f.seeds[1]);
  EXPECT_EQ(model.runs[0].loss.size(), 4u);
  EXPECT_EQ(model.runs[0].val_f1.size(), 1u);
  EXPECT_DOUBLE_EQ(model.runs[0].examples_per_s, 100.0);
  ASSERT_TRUE(model.runs[0].probs[0].has_value());
  EXPECT_FALSE(e[0].systems[1].runs[0].probs[0].has_value());
  EXPECT_EQ(e[0].systems[1].runs[0].predicted, f.rules);
  EXPECT_TRUE(e[0].systems[2].skipped);
  EXPECT_EQ(model.mode, SystemMode::kFineTune);
  EXPECT_EQ(e[0].systems[1].mode, SystemMode::kRules);
  EXPECT_EQ(e[0].systems[2].mode, SystemMode::kZeroShot);
  // in_train from the evaluation's own reference; family and source from the task id.
  ASSERT_EQ(e[0].test.size(), 6u);
  EXPECT_TRUE(e[0].test[0].in_train);
  EXPECT_FALSE(e[0].test[1].in_train);
  EXPECT_TRUE(e[0].test[4].in_train);
  EXPECT_EQ(e[0].test[2].family, "dropped_e");
  EXPECT_EQ(e[0].test[2].source, "counterfactual");
  EXPECT_EQ(e[0].test[0].source, "robofail");
  EXPECT_TRUE(e[0].test[3].unseen);
  EXPECT_FALSE(e[0].test[4].unseen);
}

// results.json's "mode" is one of the experiment's modes; anything else names the system.
TEST(HtmlReport, RefusesAnUnknownMode) {
  Fixture f;
  Json results = read_json_file((f.dir / "results.json").string());
  results["systems"][1]["mode"] = "rule";
  write_file_atomic(f.dir / "results.json", results.dump(2));
  const std::string error = testing::user_error_of([&] { load_report_folder(f.dir); });
  EXPECT_NE(error.find("results.json: systems[1]: field \"mode\": expected zero-shot, "
                       "fine-tune, rules or hybrid, got \"rule\""),
            std::string::npos)
      << error;
}

// The page's error-browser data block (<script type="application/json" id="pairs-data">).
Json browser_data_of(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"pairs-data\">";
  const size_t at = html.find(open);
  if (at == std::string::npos) return Json();
  const size_t start = at + open.size();
  return parse_json(html.substr(start, html.find("</script>", start) - start), "pairs-data");
}

TEST(HtmlReport, PageIsWellFormedAndHoldsEveryRow) {
  Fixture f;
  const std::string html = html_report(load_report_folder(f.dir), kDefaultPageSize);
  ASSERT_EQ(html.rfind("<!DOCTYPE html>\n", 0), 0u);
  EXPECT_EQ(testing::xml_well_formedness_error(html.substr(16)), "");
  // Scripts off: inside <noscript>, 6 pairs with a prediction cell for each of 3 runs (2 wrong
  // of the first seed's 6, 1 of the second's, 1 of the rules'); escaped text.
  const size_t noscript = html.find("<noscript>");
  ASSERT_NE(noscript, std::string::npos);
  const std::string rows = html.substr(noscript, html.find("</noscript>") - noscript);
  EXPECT_EQ(count_of(rows, "<tr class=\"pair\">"), 6u);
  EXPECT_EQ(count_of(rows, "<td class=\"pred "), 18u);
  EXPECT_EQ(count_of(rows, "<td class=\"pred wrong\">"), 2u + 1u + 1u);
  EXPECT_NE(rows.find("<th>Model seed 1</th>"), std::string::npos);
  EXPECT_NE(rows.find("<td class=\"pred ok\">C 0.8000</td>"), std::string::npos);
  EXPECT_NE(rows.find("hyp &amp; more"), std::string::npos);
  EXPECT_NE(rows.find("obs &lt;1&gt;"), std::string::npos);
  // Scripts on: the live table starts empty; the script builds its rows from the data block.
  EXPECT_NE(html.find("<tbody></tbody></table>"), std::string::npos);
  EXPECT_EQ(html.find("http"), std::string::npos);
  for (const char* id : {"exp1-all", "exp1-plan", "exp1-observation", "exp1-unseen", "exp1-triplet",
                         "exp1-novel", "exp1-families", "exp1-runs"}) {
    EXPECT_NE(html.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
  EXPECT_NE(html.find("checkpoint not found: download it"), std::string::npos);
  // Curves for the trained system only; confusion matrices for both that ran.
  EXPECT_EQ(count_of(html, "learning curves</text>"), 1u);
  EXPECT_EQ(count_of(html, "confusion matrix on all test pairs"), 2u);
}

// The data block holds every row: the pairs once, each run's predictions, probabilities and
// confidences, with '<', '>' and '&' escaped so that it cannot end its <script> early and the
// page stays XML.
TEST(HtmlReport, DataBlockHoldsEveryRowEscaped) {
  Fixture f;
  const std::string html = html_report(load_report_folder(f.dir), kDefaultPageSize);
  const size_t at = html.find("id=\"pairs-data\">");
  ASSERT_NE(at, std::string::npos);
  const std::string block = html.substr(at, html.find("</script>", at) - at);
  EXPECT_EQ(block.find_first_of("<&", 1), std::string::npos);
  EXPECT_NE(block.find("hyp \\u0026 more"), std::string::npos);
  EXPECT_NE(block.find("obs \\u003c1\\u003e"), std::string::npos);
  const Json data = browser_data_of(html);
  ASSERT_EQ(data.at("exps").size(), 1u);
  const Json& e = data.at("exps").at(0);
  ASSERT_EQ(e.at("pairs").size(), 6u);
  EXPECT_EQ(e.at("pairs").at(1).at(8), "hyp & more");
  EXPECT_EQ(e.at("pairs").at(1).at(7), "obs <1>");
  EXPECT_EQ(e.at("pairs").at(0).at(4), 1);  // in train
  EXPECT_EQ(e.at("pairs").at(1).at(4), 0);
  // Subset membership per pair: the dropped_e plan pair is unseen, novel and counterfactual.
  EXPECT_EQ(e.at("pairs").at(2).at(6),
            " all plan unseen novel source:counterfactual family:dropped_e ");
  EXPECT_EQ(e.at("pairs").at(2).at(2), "dropped_e");
  ASSERT_EQ(e.at("runs").size(), 3u);
  const std::vector<std::vector<Coherence>> preds = {f.seeds[0], f.seeds[1], f.rules};
  for (size_t r = 0; r < 3; ++r) {
    std::string letters;
    for (Coherence c : preds[r]) letters += to_string(c);
    EXPECT_EQ(e.at("runs").at(r).at("pred"), letters) << r;
    EXPECT_EQ(e.at("runs").at(r).at("probs").size(), 6u);
    EXPECT_EQ(e.at("runs").at(r).at("conf").size(), 6u);
  }
  EXPECT_EQ(e.at("runs").at(1).at("system"), "Model");
  EXPECT_EQ(e.at("runs").at(1).at("seed"), 1);
  // The fixture's confidence falls by 0.1 a pair; the rule checker has none.
  EXPECT_DOUBLE_EQ(e.at("runs").at(0).at("conf").at(2).get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(e.at("runs").at(0).at("probs").at(2).at(2).get<double>(), 0.6);
  EXPECT_TRUE(e.at("runs").at(2).at("conf").at(0).is_null());
  EXPECT_TRUE(e.at("runs").at(2).at("probs").at(0).is_null());
}

TEST(HtmlReport, CellsAreMeanAndSdOverSeedsWithTheExperimentsCi) {
  Fixture f;
  const std::vector<ReportExperiment> e = load_report_folder(f.dir);
  const std::string html = html_report(e, kDefaultPageSize);
  std::vector<double> macro;
  std::vector<std::vector<Coherence>> runs;
  for (const auto& p : f.seeds) {
    macro.push_back(eval::evaluate(f.test, p, f.options).macro_f1());
    runs.push_back(p);
  }
  const MeanStd ms = mean_std(macro);
  ASSERT_GT(ms.std, 0.0);
  EXPECT_NE(html.find(fmt::format("<b>{:.2f} ± {:.2f}</b>", ms.mean, ms.std)), std::string::npos);
  // Table I's CI is results.json's (aggregate.h's bootstrap, same resamples).
  std::vector<Coherence> gold;
  for (const auto& p : f.test) gold.push_back(*parse_coherence(p.label));
  const auto ci = bootstrap_macro_f1(gold, runs, 50);
  EXPECT_NE(html.find(fmt::format("[{:.2f}, {:.2f}]", ci.first, ci.second)), std::string::npos);
  // Six pairs of no paper's split: the paper's rows are not beside them.
  EXPECT_EQ(count_of(html, "<tr class=\"paper\">"), 0u);
}

TEST(HtmlReport, ChartsAndCsvFiles) {
  Fixture f;
  const std::vector<ReportExperiment> e = load_report_folder(f.dir);
  const std::vector<ReportChart> charts = report_charts(e[0], 0);
  ASSERT_EQ(charts.size(), 1u + 1u + 1u + 2u);  // curves, classes, families, 2 confusion
  for (const ReportChart& c : charts) {
    std::string root;
    EXPECT_EQ(testing::xml_well_formedness_error(c.svg, &root), "") << c.file;
    EXPECT_EQ(root, "svg");
  }
  EXPECT_EQ(charts[0].file, "1-unit-curves-model.svg");
  const std::vector<ReportCsv> csv = report_csvs(e);
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[3].file, "pairs.csv");
  // A header and 18 rows; a field with a comma or quote is quoted, quotes doubled.
  EXPECT_EQ(count_of(csv[3].content, "\n"), 19u);
  EXPECT_NE(csv[3].content.find("\"plan text, with a comma\",\"it was \"\"hot\"\"\""),
            std::string::npos);
  EXPECT_EQ(count_of(csv[2].content, ",Model,0,loss,"), 4u);
}

TEST(HtmlReport, WritesThePageAndTheFoldersUnderTheOutputRule) {
  Fixture f;
  const fs::path out = f.dir.parent_path() / "out";
  HtmlReportOptions o;
  o.dirs = {f.dir.string()};
  o.out = (out / "report.html").string();
  o.svg_dir = (out / "svg").string();
  o.csv_dir = (out / "csv").string();
  EXPECT_EQ(write_html_report(o), 1u);
  EXPECT_TRUE(fs::exists(out / "report.html"));
  EXPECT_TRUE(fs::exists(out / "svg" / "1-unit-f1-per-class.svg"));
  EXPECT_TRUE(fs::exists(out / "csv" / "tables.csv"));
  // Written again: the folders are report's own output and are replaced.
  EXPECT_EQ(write_html_report(o), 1u);
  // A folder holding something else is refused unless --force.
  write_file_atomic(out / "mine" / "notes.txt", "mine");
  o.svg_dir = (out / "mine").string();
  EXPECT_NE(testing::user_error_of([&] { write_html_report(o); }).find("mine"), std::string::npos);
  o.force = true;
  EXPECT_EQ(write_html_report(o), 1u);
}

TEST(HtmlReport, BadInputNamesTheFileAndField) {
  Fixture f;
  const fs::path pred = f.dir / "runs" / "model" / "seed-1" / "eval" / "predictions.jsonl";
  std::string text = read_file(pred);
  write_file_atomic(pred, text.substr(0, text.rfind('\n', text.size() - 2) + 1));  // one short
  std::string error = testing::user_error_of([&] { load_report_folder(f.dir); });
  EXPECT_NE(error.find(pred.string()), std::string::npos) << error;
  EXPECT_NE(error.find("5 predictions but the test split has 6"), std::string::npos) << error;
  write_file_atomic(pred, text + "{\"label\": \"X\"}\n");
  error = testing::user_error_of([&] { load_report_folder(f.dir); });
  EXPECT_NE(error.find("line 7"), std::string::npos) << error;

  write_file_atomic(f.dir / "results.json", R"({"name": "x"})");
  error = testing::user_error_of([&] { load_report_folder(f.dir); });
  EXPECT_NE(error.find("results.json"), std::string::npos) << error;
  EXPECT_NE(error.find("\"systems\""), std::string::npos) << error;
  error = testing::user_error_of([&] { load_report_folder(f.dir / "runs"); });
  EXPECT_NE(error.find("neither an experiment folder"), std::string::npos) << error;
}

// The fixture's data and first seed as a quickstart folder with one track, `track`: the model's
// run and the majority baseline (baseline.json: its label and report, no predictions file).
fs::path quickstart_of(const Fixture& f, const std::string& track_name = "generated") {
  const fs::path q = f.dir.parent_path() / "quickstart";
  const fs::path track = q / track_name;
  fs::create_directories(track);
  fs::copy(f.dir / "data", track / "data");
  fs::copy(f.dir / "runs" / "model" / "seed-0", track, fs::copy_options::recursive);
  eval::EvalOptions o = f.options;
  o.training_pairs.reset();
  const std::vector<Coherence> all_n(f.test.size(), Coherence::kN);
  write_file_atomic(
      track / "baseline.json",
      OrderedJson{{"label", "N"}, {"report", eval::report_json(eval::evaluate(f.test, all_n, o))}}
          .dump());
  write_file_atomic(
      q / "quickstart.json",
      OrderedJson{
          {"tracks", {{{"name", track_name}}}},
          {"resolved", {{"config", {{"description", "d"}, {"unseen_task_types", f.unseen}}}}}}
          .dump());
  return q;
}

TEST(HtmlReport, ReadsAQuickstartFolder) {
  Fixture f;
  const std::vector<Coherence> all_n(f.test.size(), Coherence::kN);
  const std::vector<ReportExperiment> e = load_report_folder(quickstart_of(f));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].name, "quickstart / generated");
  ASSERT_EQ(e[0].systems.size(), 2u);
  EXPECT_EQ(e[0].systems[0].runs.at(0).predicted, f.seeds[0]);
  EXPECT_EQ(e[0].systems[0].runs.at(0).loss.size(), 4u);
  EXPECT_EQ(e[0].systems[1].name, "majority class (N)");
  EXPECT_EQ(e[0].systems[1].runs.at(0).predicted, all_n);
  EXPECT_TRUE(e[0].test.at(3).unseen);
  const std::string html = html_report(e, kDefaultPageSize);
  EXPECT_EQ(testing::xml_well_formedness_error(html.substr(16)), "");
  EXPECT_EQ(count_of(html, "<tr class=\"pair\">"), 6u);
  EXPECT_EQ(count_of(html, "<td class=\"pred "), 12u);
  EXPECT_EQ(browser_data_of(html).at("exps").at(0).at("runs").size(), 2u);
  // The baseline has no `novel` subset: its row says so rather than showing zeros.
  EXPECT_NE(html.find("<tr><td>majority class (N)</td><td>–</td>"), std::string::npos);
}

// TensorBoard's smoothing: debiased, so the first point is the first value; weight 0 is none.
TEST(HtmlReport, SmoothingIsTensorBoardsDebiasedMovingAverage) {
  const std::vector<CurvePoint> raw = {{1, 1.0}, {2, 2.0}, {3, 3.0}};
  const std::vector<CurvePoint> s = ema_smoothed(raw, 0.6);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[0].value, 1.0);
  EXPECT_DOUBLE_EQ(s[1].value, (0.6 * 0.4 + 0.4 * 2.0) / (1 - 0.6 * 0.6));
  EXPECT_DOUBLE_EQ(s[2].value, ((0.6 * 0.4 + 0.4 * 2.0) * 0.6 + 0.4 * 3.0) / (1 - 0.216));
  EXPECT_DOUBLE_EQ(s[2].step, 3.0);
  const std::vector<CurvePoint> none = ema_smoothed(raw, 0.0);
  for (size_t k = 0; k < raw.size(); ++k) EXPECT_DOUBLE_EQ(none[k].value, raw[k].value);
}

TEST(HtmlReport, InlineScriptAndStyleStayValidXml) {
  // No CDATA: the inline script and style sheet must hold neither '<' nor '&'.
  for (const std::string& text :
       {report_script(), std::string(kSmoothingScript), std::string(kReportCss)}) {
    EXPECT_EQ(text.find_first_of("<&"), std::string::npos);
    EXPECT_EQ(text.find("]]>"), std::string::npos);
  }
  // The error browser's script is one function expression, whole: its parts join into it.
  const std::string script = report_script();
  EXPECT_EQ(script.rfind("\n(function () {\n  'use strict';\n", 0), 0u);
  EXPECT_EQ(script.substr(script.size() - 6), "})();\n");
  EXPECT_EQ(std::count(script.begin(), script.end(), '{'),
            std::count(script.begin(), script.end(), '}'));
}

// The paper's rows compare with numbers on the paper's test split only (the authors'
// preprocessed test.csv, wherever it was copied); beside any other test set the page says in one
// line why they are missing. A subset with no pairs is one sentence, not a table of zeros.
TEST(TrustAtTheSeams, ReportComparesLikeWithLike) {
  constexpr const char* kPaperRow = "<tr class=\"paper\">";
  const std::vector<std::string> paper_unseen = {"make salad", "warm water", "store egg"};
  {
    SCOPED_TRACE("a quickstart's generated data");
    Fixture f;
    const std::string html = html_report(load_report_folder(quickstart_of(f)), kDefaultPageSize);
    EXPECT_EQ(count_of(html, kPaperRow), 0u);
    EXPECT_EQ(count_of(html,
                       "paper rows not shown: this test set is not the paper's split (generated "
                       "data, n = 6)"),
              1u);
    // Both sources have pairs here: a table each, and no sentence about an empty one.
    EXPECT_NE(html.find("data-subset=\"source:robofail\""), std::string::npos);
    EXPECT_NE(html.find("data-subset=\"source:counterfactual\""), std::string::npos);
    EXPECT_EQ(html.find("in this test set</p>"), std::string::npos);
  }
  {
    SCOPED_TRACE("an experiment on another split");
    Fixture f;
    const std::string html = html_report(load_report_folder(f.dir), kDefaultPageSize);
    EXPECT_EQ(count_of(html, kPaperRow), 0u);
    EXPECT_EQ(count_of(html, "paper rows not shown: this test set is not the paper's split ("), 1u);
  }
  const fs::path authors_test = testing::coexp_dir() / "preprocessed" / "test.csv";
  {
    SCOPED_TRACE("an experiment on the authors' test split");
    Fixture f(authors_test, paper_unseen);
    const std::string html = html_report(load_report_folder(f.dir), kDefaultPageSize);
    EXPECT_EQ(count_of(html, kPaperRow), 5u + 3u + 3u + 3u);  // Tables I-IV
    EXPECT_EQ(html.find("paper rows not shown"), std::string::npos);
  }
  {
    SCOPED_TRACE("a quickstart's paper-split track");
    Fixture f(authors_test, paper_unseen);
    const std::string html =
        html_report(load_report_folder(quickstart_of(f, "paper-split")), kDefaultPageSize);
    EXPECT_EQ(count_of(html, kPaperRow), 5u + 3u + 3u + 3u);
    EXPECT_EQ(html.find("paper rows not shown"), std::string::npos);
  }
  {
    SCOPED_TRACE("a test set without RoboFail pairs");
    std::vector<PairRecord> pairs = test_pairs();
    for (PairRecord& p : pairs) {
      if (p.task_id == "boilWater-1") p.task_id = "boilWater-1-autogen_dropped_c";
    }
    const fs::path file = testing::make_temp_dir("html-report-cf") / "test.csv";
    write_pairs_tsv(file.string(), pairs);
    Fixture f(file);
    const std::string html = html_report(load_report_folder(quickstart_of(f)), kDefaultPageSize);
    EXPECT_EQ(count_of(html, "no RoboFail pairs in this test set"), 1u);
    EXPECT_EQ(html.find("data-subset=\"source:robofail\""), std::string::npos);
    EXPECT_NE(html.find("data-subset=\"source:counterfactual\""), std::string::npos);
  }
}

}  // namespace
}  // namespace cohex::pipeline
