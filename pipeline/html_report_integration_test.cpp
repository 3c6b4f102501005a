// `cohex report` in a real browser: the tiny experiment (tests/testdata/
// experiment-tiny.json, about 10 s) is run once for the whole suite; its report.html, written by
// `cohex experiment` beside results.md, and `cohex report`'s own, with --svg-dir and --csv, are
// then opened in headless Chromium (Debian's, as explain's test does). Each filter is set in the
// page's address, the DOM dumped after the script ran, and its visible rows counted against
// counts taken from the run folders themselves (test.csv, predictions.jsonl, report.json), not
// from the page. Console errors are read from Chromium's log; a host resolver that resolves
// nothing turns any network request into one. The screenshot is decoded with zlib
// (explain/png_check.h) for its size and its number of distinct colours (a blank page has one).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "core/pair_record.h"
#include "explain/png_check.h"
#include "tests/testing.h"
#include "tests/text_overlap.h"
#include "tests/xml_check.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

constexpr char kDoctype[] = "<!DOCTYPE html>\n";
constexpr char kByConfidence[] = "system=BERT&gold=C&sort=conf-desc";

// The checker has no DTD support; the one declaration the page starts with is taken off.
std::string xml_error_of_page(const std::string& html) {
  if (html.rfind(kDoctype, 0) != 0) return "page does not start with <!DOCTYPE html>";
  return testing::xml_well_formedness_error(html.substr(sizeof(kDoctype) - 1));
}

class HtmlReportIntegration : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_EQ(std::system("command -v chromium >/dev/null 2>&1"), 0)
        << "chromium is not installed (scripts/bootstrap.sh installs Debian's chromium)";
    dir_ = new fs::path(testing::make_temp_dir("html-report-it"));
    const fs::path config = testing::source_dir() / "tests/testdata/experiment-tiny.json";
    testing::coexp_dir();
    auto r = run_cohex("--threads 2 experiment " + shell_quote(config.string()) + " --models-dir " +
                       shell_quote(testing::fixtures_dir().string()) + " --out " +
                       shell_quote(exp().string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    auto rep = run_cohex("report " + shell_quote(exp().string()) + " --out " +
                         shell_quote(page().string()) + " --svg-dir " +
                         shell_quote((*dir_ / "svg").string()) + " --csv " +
                         shell_quote((*dir_ / "csv").string()));
    ASSERT_EQ(rep.exit_code, 0) << rep.output;
  }
  static void TearDownTestSuite() { delete dir_; }

  static fs::path exp() { return *dir_ / "tiny"; }
  static fs::path page() { return *dir_ / "report.html"; }

  // Chromium on the page with `fragment` as its address's hash; returns the DOM after the script
  // ran (or the screenshot's bytes with `screenshot`), and the log in `*log`.
  static std::string chromium(const std::string& fragment, std::string* log, bool screenshot) {
    static int n = 0;
    const fs::path out = *dir_ / ("chromium-" + std::to_string(++n));
    fs::create_directories(out);
    const fs::path result = out / (screenshot ? "shot.png" : "dom.html");
    const std::string url = "file://" + fs::absolute(page()).string() + "#" + fragment;
    const std::string cmd =
        "cd " + shell_quote(out.string()) + " && HOME=" + shell_quote(out.string()) +
        " timeout 120 chromium --headless --no-sandbox --disable-gpu --hide-scrollbars "
        "--no-first-run --disable-extensions --disable-background-networking "
        "--host-resolver-rules='MAP * ~NOTFOUND' --enable-logging=stderr --v=0 "
        "--user-data-dir=" +
        shell_quote((out / "profile").string()) +
        (screenshot ? " --window-size=1400,1000 --screenshot=" + shell_quote(result.string()) +
                          " " + shell_quote(url) + " >/dev/null"
                    : " --dump-dom " + shell_quote(url) + " >" + shell_quote(result.string())) +
        " 2>" + shell_quote((out / "chromium.log").string());
    const int rc = std::system(cmd.c_str());
    *log = read_file(out / "chromium.log");
    EXPECT_EQ(rc, 0) << "chromium failed: " << *log;
    return fs::exists(result) ? read_file(result) : "";
  }

  // The <tr class="pair ..."> start tags the script put in the live table (#pairs) of the dumped
  // DOM; the scripts-off tables inside <noscript> are not counted. The script builds the shown
  // page only, so every row there is visible; one it hid would be a defect.
  struct Rows {
    std::vector<std::string> visible;
  };
  static Rows rows_of(const std::string& dom) {
    Rows r;
    const size_t start = dom.find("<table id=\"pairs\"");
    EXPECT_NE(start, std::string::npos) << "no live table";
    if (start == std::string::npos) return r;
    const std::string table = dom.substr(start, dom.find("</table>", start) - start);
    static const std::regex tag("<tr class=\"pair [^>]*>");
    for (auto it = std::sregex_iterator(table.begin(), table.end(), tag);
         it != std::sregex_iterator(); ++it) {
      EXPECT_EQ(it->str().find(" hidden"), std::string::npos) << it->str();
      r.visible.push_back(it->str());
    }
    return r;
  }

  static std::string attr(const std::string& tag, const std::string& name) {
    const size_t at = tag.find(" " + name + "=\"");
    if (at == std::string::npos) return "";
    const size_t start = at + name.size() + 3;
    return tag.substr(start, tag.find('"', start) - start);
  }

  // The DOM after the script ran with `fragment` in the address, each loaded once (Chromium
  // takes seconds a page); fails on console errors and on a script that did not finish.
  static const std::string& dom(const std::string& fragment) {
    static std::map<std::string, std::string> cache;
    auto it = cache.find(fragment);
    if (it != cache.end()) return it->second;
    std::string log;
    std::string d = chromium(fragment, &log, false);
    EXPECT_NE(d.find("data-report-script=\"ready\""), std::string::npos)
        << fragment << ": the script did not finish\n"
        << log;
    expect_clean_console(log, fragment);
    return cache.emplace(fragment, std::move(d)).first->second;
  }
  static Rows filtered(const std::string& fragment) { return rows_of(dom(fragment)); }

  static void expect_clean_console(const std::string& log, const std::string& what) {
    for (const std::string& line : split_lines(log)) {
      // Console messages (errors, uncaught exceptions, failed loads) are logged as CONSOLE.
      EXPECT_EQ(line.find("CONSOLE"), std::string::npos) << what << ": " << line;
      EXPECT_EQ(line.find("net::ERR"), std::string::npos) << what << ": " << line;
    }
  }

  static const Json& system_json(const Json& results, const std::string& name) {
    for (const Json& s : results.at("systems")) {
      if (s.at("name") == name) return s;
    }
    throw std::runtime_error("no system " + name);
  }

  static void check_page_beside_results();
  static void check_fetches_nothing();
  static void check_tables_in_dom();
  static void check_filters();
  static void check_screenshot();

  static fs::path* dir_;
};

fs::path* HtmlReportIntegration::dir_ = nullptr;

void HtmlReportIntegration::check_page_beside_results() {
  ASSERT_TRUE(fs::exists(exp() / "report.html"));
  ASSERT_TRUE(fs::exists(exp() / "results.md"));
  const std::string html = read_file(page());
  // Built from the same files by the same binary: `cohex report` gives the same page.
  EXPECT_EQ(read_file(exp() / "report.html"), html);
  EXPECT_EQ(xml_error_of_page(html), "");
  for (const fs::path& svg : fs::directory_iterator(*dir_ / "svg")) {
    if (svg.extension() != ".svg") continue;
    std::string root;
    EXPECT_EQ(testing::xml_well_formedness_error(read_file(svg), &root), "") << svg;
    EXPECT_EQ(root, "svg") << svg;
  }
  // Curves for the three fine-tuned systems, confusion matrices for the six that ran.
  size_t curves = 0, confusion = 0;
  for (const fs::path& f : fs::directory_iterator(*dir_ / "svg")) {
    curves += f.filename().string().find("-curves-") != std::string::npos;
    confusion += f.filename().string().find("-confusion-") != std::string::npos;
  }
  EXPECT_EQ(curves, 3u);
  EXPECT_EQ(confusion, 6u);
  // The CSV files: BERT's Table I cell over its two seeds, and a header for every prediction.
  const std::string summary = read_file(*dir_ / "csv" / "summary.csv");
  EXPECT_NE(summary.find("\ntiny-fixtures,BERT,all,364,2,"), std::string::npos) << summary;
  const std::string pairs_csv = read_file(*dir_ / "csv" / "pairs.csv");
  EXPECT_EQ(pairs_csv.rfind("experiment,system,seed,index,task_id,", 0), 0u);
  EXPECT_NE(read_file(*dir_ / "csv" / "curves.csv").find(",BERT,1,val_macro_f1,"),
            std::string::npos);
}

void HtmlReportIntegration::check_fetches_nothing() {
  const std::string html = read_file(page());
  // Nothing a browser would load: no src, no href but in-page anchors, no url() or @import, no
  // URL in any attribute, the script or the style sheet. (Text may quote a URL, e.g. a skipped
  // system's `git clone https://...` hint; text is never fetched.)
  EXPECT_EQ(html.find(" src="), std::string::npos);
  static const std::regex href(" href=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), href); it != std::sregex_iterator();
       ++it) {
    EXPECT_EQ((*it)[1].str().rfind("#", 0), 0u) << it->str();
  }
  static const std::regex attr_url("=\"[^\"]*(https?:|file:|//)[^\"]*\"");
  EXPECT_FALSE(std::regex_search(html, attr_url));
  const size_t script = html.find("<script>");
  ASSERT_NE(script, std::string::npos);
  const std::string code = html.substr(script, html.find("</script>") - script);
  const size_t style = html.find("<style>");
  const std::string css = html.substr(style, html.find("</style>") - style);
  for (const char* bad : {"http", "fetch(", "XMLHttpRequest", "import", "url(", "src"}) {
    EXPECT_EQ(code.find(bad), std::string::npos) << bad;
    EXPECT_EQ(css.find(bad), std::string::npos) << bad;
  }
}

// Every table is in the DOM; every row is in the page as written (scripts off) and, unfiltered,
// in the script's table.
void HtmlReportIntegration::check_tables_in_dom() {
  const std::string& d = dom(kByConfidence);
  for (const char* id : {"exp1-all", "exp1-plan", "exp1-observation", "exp1-unseen", "exp1-triplet",
                         "exp1-novel", "exp1-source-robofail", "exp1-source-counterfactual",
                         "exp1-families", "exp1-runs", "pairs"}) {
    EXPECT_NE(d.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
  for (const char* text : {"Table I ", "Table II ", "Table III ", "Table IV ", "Learning curves",
                           "Confusion matrices", "example/not-downloaded", "Error browser"}) {
    EXPECT_NE(d.find(text), std::string::npos) << text;
  }
  // 9 runs (2 zero-shot, 3 × 2 seeds, rules) × 364 pairs: in the page as written, inside
  // <noscript>, one row per pair and a prediction cell per run; and with no filter, all of them
  // on the script's one page (20 000 rows a page), none repeated.
  const std::string html = read_file(page());
  const size_t noscript = html.find("<noscript>");
  ASSERT_NE(noscript, std::string::npos);
  const std::string off = html.substr(noscript, html.find("</noscript>") - noscript);
  auto count = [](const std::string& text, const std::string& needle) {
    size_t n = 0;
    for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
      ++n;
    return n;
  };
  EXPECT_EQ(count(off, "<tr class=\"pair\">"), 364u);
  EXPECT_EQ(count(off, "<td class=\"pred "), 9u * 364u);
  const std::string& all = dom("");
  EXPECT_EQ(rows_of(all).visible.size(), 9u * 364u);
  EXPECT_NE(all.find("3276 of 3276 rows match; showing 1–3276"), std::string::npos);
}

void HtmlReportIntegration::check_filters() {
  const std::vector<PairRecord> test =
      read_pairs_tsv(testing::coexp_dir() / "preprocessed" / "test.csv");
  const Json results = read_json_file((exp() / "results.json").string());
  size_t gold_c = 0, dropped_e = 0;
  for (const PairRecord& p : test) {
    gold_c += p.label == "C";
    dropped_e += p.task_id.size() > 18 &&
                 p.task_id.compare(p.task_id.size() - 18, 18, "-autogen_dropped_e") == 0;
  }
  ASSERT_GT(gold_c, 0u);
  ASSERT_GT(dropped_e, 0u);

  // System and gold label, ordered by confidence: BERT's two seeds' C pairs, highest first.
  Rows r = filtered(kByConfidence);
  ASSERT_EQ(r.visible.size(), 2 * gold_c);
  double previous = 2.0;
  for (const std::string& tag : r.visible) {
    EXPECT_EQ(attr(tag, "data-system"), "BERT");
    EXPECT_EQ(attr(tag, "data-gold"), "C");
    const double conf = std::stod(attr(tag, "data-conf"));
    EXPECT_LE(conf, previous);
    previous = conf;
  }

  // Predicted label and misclassified only: the rule checker's E predictions of another label,
  // counted from its predictions.jsonl against test.csv.
  const fs::path rules_run = system_json(results, "Rules").at("runs").at(0).get<std::string>();
  const std::vector<std::string> lines = split_lines(read_file(rules_run / "predictions.jsonl"));
  size_t wrong_e = 0;
  for (size_t i = 0; i < test.size(); ++i) {
    const std::string predicted = parse_json(lines.at(i), "rules").at("label");
    wrong_e += predicted == "E" && test[i].label != "E";
  }
  ASSERT_GT(wrong_e, 0u);
  r = filtered("system=Rules&pred=E&errors=1");
  EXPECT_EQ(r.visible.size(), wrong_e);

  // Subset: `novel` as the evaluation counted it (results.json), times Ours' two seeds.
  const long long novel =
      system_json(results, "Ours").at("subsets").at("novel").at("n").get<long long>();
  r = filtered("subset=novel&system=Ours");
  EXPECT_EQ(r.visible.size(), static_cast<size_t>(2 * novel));

  // Family over all nine runs, 100 rows a page: the second page holds the rest.
  const std::string& d = dom("family=dropped_e&size=100&page=2");
  r = rows_of(d);
  ASSERT_GT(9 * dropped_e, 100u);
  EXPECT_EQ(r.visible.size(), 9 * dropped_e - 100);
  for (const std::string& tag : r.visible) EXPECT_EQ(attr(tag, "data-family"), "dropped_e");
  EXPECT_NE(d.find(std::to_string(9 * dropped_e) + " of 3276 rows match; showing 101–" +
                   std::to_string(9 * dropped_e)),
            std::string::npos);
  EXPECT_NE(d.find("page 2 of 2"), std::string::npos);
}

void HtmlReportIntegration::check_screenshot() {
  std::string log;
  const std::string png = chromium("", &log, true);
  expect_clean_console(log, "screenshot");
  ASSERT_GT(png.size(), 1000u) << log;
  const auto info = explain::testing::decode_png(png);
  ASSERT_EQ(info.error, "");
  EXPECT_EQ(info.width, 1400u);
  EXPECT_EQ(info.height, 1000u);
  // Tables, coloured paper rows and text: far more than the single colour of a blank page.
  EXPECT_GT(info.distinct_colours, 50u);
  if (const char* keep = std::getenv("COHEX_KEEP_SCREENSHOT")) {
    write_file_atomic(keep, png);
  }
}

// One test, so that CTest (which runs every test in a process of its own) runs the tiny
// experiment once for all of these checks.
TEST_F(HtmlReportIntegration, TinyExperimentReportInChromium) {
  {
    SCOPED_TRACE("ExperimentWritesTheSameWellFormedPageBesideResults");
    check_page_beside_results();
  }
  {
    SCOPED_TRACE("PageFetchesNothing");
    check_fetches_nothing();
  }
  {
    SCOPED_TRACE("EveryTableIsInTheDom");
    check_tables_in_dom();
  }
  {
    SCOPED_TRACE("EachFilterNarrowsTheRowsToTheRightCount");
    check_filters();
  }
  {
    SCOPED_TRACE("ScreenshotIsDrawn");
    check_screenshot();
  }
}

// Single training runs, as small as `cohex train` and `cohex pretrain` allow: the tiny DeBERTa
// fixture on the golden pairs, validated every few steps so that the curves have several points.
struct TrainingFolders {
  fs::path train, pretrain;
};

TrainingFolders tiny_training_runs(const fs::path& dir) {
  const Json golden =
      read_json_file((testing::fixtures_dir() / "deberta-v3-tiny.golden.json").string());
  std::vector<PairRecord> pairs;
  for (const Json& e : golden.at("training").at("examples")) {
    pairs.push_back({"golden-" + std::to_string(pairs.size()), "boil water", "plan",
                     e.at("premise").get<std::string>(), e.at("hypothesis").get<std::string>(),
                     e.at("label").get<std::string>()});
  }
  write_pairs_tsv((dir / "train.tsv").string(), pairs);
  write_pairs_tsv((dir / "val.tsv").string(),
                  std::vector<PairRecord>(pairs.begin(), pairs.begin() + 8));
  const fs::path tiny = testing::fixtures_dir() / "deberta-v3-tiny";
  TrainingFolders out{dir / "train-run", dir / "pretrain-run"};
  Json train;
  train["model"] = {{"init", tiny.string()}};
  train["data"] = {{"train", (dir / "train.tsv").string()}, {"val", (dir / "val.tsv").string()}};
  train["train"] = {{"epochs", 2}, {"batch_size", 4}, {"eval_every", 3}, {"threads", 1}};
  train["output_dir"] = out.train.string();
  write_file_atomic(dir / "train.json", train.dump(2));
  Json arch = read_json_file((tiny / "config.json").string());
  arch.erase("id2label");
  arch.erase("label2id");
  write_file_atomic(dir / "arch.json", arch.dump(2));
  Json pretrain;
  pretrain["model"] = {
      {"init", (dir / "arch.json").string()}, {"tokenizer", tiny.string()}, {"max_length", 64}};
  pretrain["corpus"] = {{"files", {(dir / "train.tsv").string()}}, {"val_fraction", 0.25}};
  pretrain["objective"] = {{"type", "mlm"}};
  pretrain["train"] = {{"epochs", 3},     {"batch_size", 4}, {"learning_rate", 3e-3},
                       {"eval_every", 3}, {"threads", 1},    {"seed", 3}};
  pretrain["output_dir"] = out.pretrain.string();
  write_file_atomic(dir / "pretrain.json", pretrain.dump(2));
  for (const char* command : {"train", "pretrain"}) {
    auto r = run_cohex(std::string("--quiet ") + command + " --config " +
                       shell_quote((dir / (std::string(command) + ".json")).string()));
    EXPECT_EQ(r.exit_code, 0) << command << ": " << r.output;
  }
  return out;
}

// The number of points of the chart of `series` on the page ("" when it has no chart), as its
// group says and as its raw line has them.
std::pair<long long, size_t> chart_points(const std::string& html, const std::string& series) {
  const size_t at = html.find("<g class=\"scalar\" data-series=\"" + series + "\" data-points=\"");
  if (at == std::string::npos) return {-1, 0};
  const size_t number = html.find("data-points=\"", at) + 13;
  const long long said = std::stoll(html.substr(number));
  const size_t end = html.find("</g>", at);
  const size_t raw = html.find("class=\"raw\"", at);
  if (raw > end) return {said, said == 1 ? 1u : 0u};  // a single point is a dot
  const size_t start = html.rfind("points=\"", raw) + 8;
  const std::string points = html.substr(start, html.find('"', start) - start);
  return {said, static_cast<size_t>(std::count(points.begin(), points.end(), ','))};
}

// `cohex report` on one `cohex train` folder and on one `cohex pretrain` folder: the curves of
// their train_log.jsonl (loss, learning rate, gradient norm, validation metrics, throughput),
// each series with its points, raw and smoothed.
TEST(TrustAtTheSeams, ReportShowsASingleTrainingRunsCurves) {
  const fs::path dir = testing::make_temp_dir("report-training");
  const TrainingFolders runs = tiny_training_runs(dir);
  const std::vector<std::pair<fs::path, std::vector<std::string>>> cases = {
      {runs.train,
       {"train/loss", "train/lr", "train/grad_norm", "train/examples_per_s", "val/macro_f1",
        "val/loss"}},
      {runs.pretrain,
       {"train/loss", "train/lr", "train/grad_norm", "train/tokens_per_s", "val/loss",
        "val/accuracy", "val/perplexity"}}};
  for (const auto& [folder, series] : cases) {
    SCOPED_TRACE(folder.string());
    const fs::path page = folder.parent_path() / (folder.filename().string() + ".html");
    auto r = run_cohex("report " + shell_quote(folder.string()) + " --out " +
                       shell_quote(page.string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const std::string html = read_file(page);
    EXPECT_EQ(xml_error_of_page(html), "");
    for (const std::string& name : series) {
      const auto [said, drawn] = chart_points(html, name);
      EXPECT_GT(said, 1) << name << " has no chart with points";
      EXPECT_EQ(static_cast<long long>(drawn), said) << name;
    }
    // Smoothed as TensorBoard smooths, with its slider; the raw values faint behind.
    EXPECT_NE(html.find("class=\"smooth\""), std::string::npos);
    EXPECT_NE(html.find("type=\"range\""), std::string::npos);
    EXPECT_NE(html.find("value=\"0.60\""), std::string::npos);
    // No test split, so no error browser and no tables.
    EXPECT_EQ(html.find("id=\"errors\""), std::string::npos);
    EXPECT_EQ(html.find("Table I"), std::string::npos);
  }
}

// A quickstart's report.html and `cohex report`'s page over it and over a training and a
// pretraining run, in headless Chromium at 800 and 1280 px: no two pieces of text overlap and no
// chart text is cut at its chart's edge. The same check must flag a page made to fail.
TEST(TrustAtTheSeams, ReportHasNoOverlappingText) {
  if (!testing::chromium_available()) {
    GTEST_SKIP() << "chromium is not installed (scripts/bootstrap.sh installs Debian's chromium)";
  }
  // Legend swatches count as text, and chart text must stay inside its chart.
  testing::TextOverlapOptions options;
  options.swatches = true;
  options.chart_edges = true;
  const fs::path dir = testing::make_temp_dir("report-overlap");
  {
    SCOPED_TRACE("negative control");
    const fs::path page = dir / "control.html";
    write_file_atomic(
        page,
        "<!DOCTYPE html>\n<html><body>\n"
        "<div style=\"position:absolute;left:10px;top:10px;font-size:20px\">first text</div>\n"
        "<div style=\"position:absolute;left:40px;top:16px;font-size:20px\">second text</div>\n"
        "<svg width=\"200\" height=\"60\" style=\"position:absolute;left:10px;top:100px\">"
        "<text x=\"10\" y=\"30\" font-size=\"14\">legend one</text>"
        "<text x=\"40\" y=\"32\" font-size=\"14\">legend two</text>"
        "<text x=\"150\" y=\"50\" font-size=\"14\">cut off here</text>"
        "<rect x=\"60\" y=\"40\" width=\"12\" height=\"12\"/>"
        "<text x=\"10\" y=\"50\" font-size=\"14\">under a swatch</text></svg>\n"
        "<p style=\"position:absolute;left:10px;top:300px\">apart</p>\n</body></html>\n");
    const testing::TextOverlapReport found = testing::text_overlap_report(page, 800, options);
    const std::string all = testing::describe(found.overlaps) + testing::describe(found.cut);
    EXPECT_TRUE(testing::has_overlap(found.overlaps, "first text", "second text")) << all;
    EXPECT_TRUE(testing::has_overlap(found.overlaps, "legend one", "legend two")) << all;
    EXPECT_TRUE(testing::has_overlap(found.overlaps, "under a swatch", "swatch")) << all;
    ASSERT_EQ(found.cut.size(), 1u) << all;
    EXPECT_EQ(found.cut[0].text, "cut off here");
    EXPECT_EQ(all.find("apart"), std::string::npos) << all;
  }
  const fs::path qs = dir / "qs";
  auto r = run_cohex("--threads 2 --quiet quickstart --out " + shell_quote(qs.string()) +
                     " --count 100 --epochs 1 --max-train-pairs 100 --no-paper-split");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const TrainingFolders runs = tiny_training_runs(dir);
  const fs::path combined = dir / "combined.html";
  r = run_cohex("report " + shell_quote(qs.string()) + " " + shell_quote(runs.train.string()) +
                " " + shell_quote(runs.pretrain.string()) + " --out " +
                shell_quote(combined.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const fs::path& page : {qs / "report.html", combined}) {
    for (int width : {800, 1280}) {
      SCOPED_TRACE(page.string() + " at " + std::to_string(width) + " px");
      const testing::TextOverlapReport report = testing::text_overlap_report(page, width, options);
      EXPECT_EQ(report.width, width);
      EXPECT_GT(report.texts, 200);  // the page was measured
      EXPECT_TRUE(report.overlaps.empty()) << testing::describe(report.overlaps);
      EXPECT_TRUE(report.cut.empty()) << testing::describe(report.cut);
    }
  }
}

}  // namespace
}  // namespace cohex
