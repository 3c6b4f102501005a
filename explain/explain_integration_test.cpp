// `cohex explain` end to end: on generated episodes of every failure family with the
// deberta-v3-tiny fixture, each result is a refined explanation that the model itself (checked
// again through `cohex predict`) classifies ⊨, or the template presented as the fallback with
// an explicit reason why nothing coherent was found; bad input exits 2; and
// explanation.html fits 800, 1000 and 1400 px in headless Chromium with no text or table clipped
// (measured in the page), renders to a non-blank screenshot, and it and explanation.svg are
// well-formed XML.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "explain/png_check.h"
#include "model/weights.h"
#include "tests/testing.h"
#include "tests/text_overlap.h"
#include "tests/xml_check.h"

namespace cohex {
namespace {

namespace fs = std::filesystem;
using testing::run_cohex;
using testing::shell_quote;

const char* const kFamilies[] = {"wrong_order", "dropped", "blocking", "action-failed", "missing"};

fs::path model_dir() { return testing::fixtures_dir() / "deberta-v3-tiny"; }

// Generated once per process: 40 episodes cover every family and variant.
fs::path episodes_file() {
  static fs::path path;
  if (path.empty()) {
    fs::path dir = testing::make_temp_dir("explain-episodes");
    fs::path p = dir / "episodes.json";
    auto r =
        run_cohex("-q datagen --config " +
                  shell_quote((testing::source_dir() / "configs/datagen/paper-cf.json").string()) +
                  " --episodes --count 40 --seed 11 --out " + shell_quote(p.string()));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    path = p;
  }
  return path;
}

// The random fixture's margins are arbitrary (some above the default 0.1, some below): a margin
// of 0 takes its labels as they come, so that the paths are those its labels drive.
testing::CommandResult explain(int index,
                               const fs::path& out,
                               const fs::path& model = model_dir(),
                               const std::string& extra = "--min-margin 0") {
  return run_cohex("explain --episode " + shell_quote(episodes_file().string()) + " --index " +
                   std::to_string(index) + " --model " + shell_quote(model.string()) + " --out " +
                   shell_quote(out.string()) + " " + extra);
}

// A copy of the fixture, file by file: the fixtures may be read-only, and the copies must be
// removable.
fs::path fixture_copy(const std::string& name) {
  fs::path dir = testing::make_temp_dir("explain-model-" + name) / "model";
  fs::create_directories(dir);
  for (const auto& entry : fs::directory_iterator(model_dir())) {
    fs::path to = dir / entry.path().filename();
    fs::copy_file(entry.path(), to);
    fs::permissions(to, fs::perms::owner_write, fs::perm_options::add);
  }
  return dir;
}

// The random tiny model says "entailment" (its output 0) for almost every pair, which only
// exercises the ⊨ path. Copies of it whose output 0 is named "neutral" or "contradiction"
// drive the ⊭ search and the ⊥ template through the whole command as well.
fs::path relabelled_model(const std::string& first_label) {
  fs::path dir = fixture_copy(first_label);
  Json config = read_json_file((dir / "config.json").string());
  std::vector<std::string> names = {"entailment", "neutral", "contradiction"};
  std::swap(names[0], *std::find(names.begin(), names.end(), first_label));
  config["id2label"] = Json::object();
  config["label2id"] = Json::object();
  for (size_t k = 0; k < names.size(); ++k) {
    config["id2label"][std::to_string(k)] = names[k];
    config["label2id"][names[k]] = k;
  }
  write_file_atomic(dir / "config.json", config.dump(2));
  return dir;
}

// A copy of the fixture that ignores its input, as a model trained too briefly does: its
// classifier's weight is zero and its bias the log of P(E) 0.350, P(N) 0.326, P(C) 0.325 (the
// fixture's outputs are entailment, neutral, contradiction), so every pair gets those.
fs::path constant_model() {
  fs::path dir = fixture_copy("constant");
  model::TensorMap weights = model::read_safetensors(dir / "model.safetensors");
  weights.at("classifier.weight").zero_();
  weights.at("classifier.bias") = torch::log(torch::tensor({0.350, 0.326, 0.325}));
  fs::remove(dir / "pytorch_model.bin");  // one weights file, the one changed
  model::write_safetensors(dir / "model.safetensors", weights);
  return dir;
}

// Runs the first episode of each family (both variants, or only _e when `both` is false).
void every_family(const fs::path& model, const std::string& name, bool both = true) {
  Json episodes = read_json_file(episodes_file().string());
  ASSERT_TRUE(episodes.is_array());
  // The first episode of each family and variant.
  std::map<std::string, int> pick;
  for (size_t k = 0; k < episodes.size(); ++k) {
    std::string key =
        episodes[k].value("failure_type", "") + "_" + episodes[k].value("variant", "");
    bool wanted = both || episodes[k].value("variant", "") == "e";
    if (wanted && !pick.count(key)) pick[key] = static_cast<int>(k);
  }
  for (const char* f : kFamilies) {
    EXPECT_TRUE(pick.count(std::string(f) + "_e")) << f << "_e missing from the episodes";
    if (both) EXPECT_TRUE(pick.count(std::string(f) + "_c")) << f << "_c missing";
  }
  fs::path dir = testing::make_temp_dir("explain-families-" + name);
  std::string recheck;  // the refined pairs, for `cohex predict`
  int found = 0;
  for (const auto& [key, index] : pick) {
    SCOPED_TRACE(key);
    fs::path out = dir / key;
    auto r = explain(index, out, model);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    Json doc = read_json_file((out / "explanation.json").string());
    const Json& fin = doc.at("final");
    std::cout << "[ explain ] " << name << " " << key << " (episode " << index << "): base "
              << doc["base"]["verdict"].get<std::string>() << ", "
              << doc["classifications"].get<int>() << " classifications, searched "
              << doc["searched"].dump() << " -> ";
    EXPECT_TRUE(fin.at("presented").get<bool>());
    ASSERT_TRUE(doc.at("refined").is_object());
    if (fin.at("coherent").get<bool>()) {
      ++found;
      const Json& ref = doc.at("refined");
      std::cout << "⊨ at step " << ref["step"] << " (" << ref["how"].get<std::string>() << ", "
                << ref["graphic"].get<std::string>() << ")\n";
      EXPECT_EQ(ref.at("verdict"), "E");
      ASSERT_FALSE(ref.at("support").empty());
      for (const auto& c : ref["support"]) {
        EXPECT_EQ(c.at("label"), "E");
        EXPECT_EQ(c.at("hypothesis"), ref.at("text"));
        recheck += Json({{"premise", c["premise"]}, {"hypothesis", c["hypothesis"]}}).dump() + "\n";
      }
    } else {
      std::cout << "fallback (" << fin.at("verdict").get<std::string>()
                << "): " << fin.at("reason").get<std::string>() << "\n";
      EXPECT_TRUE(doc["refined"].at("fallback").get<bool>());
      EXPECT_EQ(doc["refined"].at("text"), doc.at("template"));
      EXPECT_FALSE(fin.at("reason").get<std::string>().empty());
    }
    // Every classification has probabilities that sum to one.
    for (const auto& check : doc.at("checks")) {
      for (const auto& c : check.at("classifications")) {
        double s = c["probs"]["C"].get<double>() + c["probs"]["E"].get<double>() +
                   c["probs"]["N"].get<double>();
        EXPECT_NEAR(s, 1.0, 1e-4);
      }
    }
    std::string svg = read_file(out / "explanation.svg");
    std::string root;
    EXPECT_EQ(testing::xml_well_formedness_error(svg, &root), "");
    EXPECT_EQ(root, "svg");
    std::string html = read_file(out / "explanation.html");
    EXPECT_NE(html.find("<svg"), std::string::npos);
    EXPECT_NE(html.find(doc["base"]["text"].get<std::string>().substr(0, 10)), std::string::npos);
  }
  std::cout << "[ explain ] " << name << ": " << found << " of " << pick.size()
            << " episodes ended coherent, the others with the template as the fallback\n";
  if (!recheck.empty()) {
    // The model itself, through another command, agrees that the presented pairs are ⊨.
    fs::path in = dir / "refined.jsonl", preds = dir / "preds.jsonl";
    write_file_atomic(in, recheck);
    auto r = run_cohex("-q predict --model " + shell_quote(model.string()) + " --data " +
                       shell_quote(in.string()) + " --out " + shell_quote(preds.string()));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::string text = read_file(preds);
    size_t pos = 0, lines = 0;
    while (pos < text.size()) {
      size_t nl = text.find('\n', pos);
      Json p = Json::parse(text.substr(pos, nl - pos));
      EXPECT_EQ(p.at("label"), "E") << text.substr(pos, nl - pos);  // predictions format
      ++lines;
      pos = nl + 1;
    }
    EXPECT_EQ(lines, static_cast<size_t>(std::count(recheck.begin(), recheck.end(), '\n')));
  }
}

TEST(ExplainIntegration, EveryFamilyEndsCoherentOrSaysWhy) { every_family(model_dir(), "fixture"); }

TEST(ExplainIntegration, UnsupportedAndContradictedPathsEndToEnd) {
  every_family(relabelled_model("neutral"), "always-N", false);
  every_family(relabelled_model("contradiction"), "always-C", false);
}

// A margin no label of the random fixture reaches: nothing is coherent, the template is
// presented as the fallback (uncertain when the classifier said ⊨ of it), and the options are
// recorded.
TEST(ExplainIntegration, AMarginNoLabelReachesPresentsTheTemplateAsTheFallback) {
  fs::path dir = testing::make_temp_dir("explain-margin");
  auto r = explain(0, dir / "out", model_dir(), "--min-margin 0.99 --attempts 2 --no-single-part");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  Json doc = read_json_file((dir / "out" / "explanation.json").string());
  EXPECT_EQ(doc["options"]["min_margin"], 0.99);
  EXPECT_EQ(doc["options"]["attempts"], 2);
  EXPECT_FALSE(doc["options"]["single_part"].get<bool>());
  EXPECT_LE(doc["searched"].size(), 2u);
  const Json& fin = doc.at("final");
  EXPECT_TRUE(fin.at("presented").get<bool>());
  EXPECT_FALSE(fin.at("coherent").get<bool>());
  EXPECT_NE(r.output.find("presenting the template as the fallback"), std::string::npos)
      << r.output;
  EXPECT_TRUE(doc["refined"]["fallback"].get<bool>());
  EXPECT_EQ(doc["refined"]["text"], doc["template"]);
  const std::string outcome = fin.at("outcome").get<std::string>();
  EXPECT_EQ(outcome, doc["refined"]["verdict"] == "E" ? "uncertain" : "fallback");
  EXPECT_FALSE(doc["base"]["certain"].get<bool>());
}

// --all: every episode in its own folder, and a summary whose counts add up
// to the episodes and agree with the folders' own explanation.json.
TEST(ExplainIntegration, AllEpisodesWithASummary) {
  fs::path dir = testing::make_temp_dir("explain-all");
  fs::path few = dir / "few.json";
  Json episodes = read_json_file(episodes_file().string());
  Json six = Json::array();
  for (size_t k = 0; k < 6; ++k) six.push_back(episodes[k]);
  write_file_atomic(few, six.dump());
  auto r = run_cohex("explain --all --episode " + shell_quote(few.string()) + " --model " +
                     shell_quote(model_dir().string()) + " --out " +
                     shell_quote((dir / "out").string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("explain: 6 episodes"), std::string::npos) << r.output;
  Json summary = read_json_file((dir / "out" / "summary.json").string());
  EXPECT_EQ(summary.at("episodes"), 6);
  int total = 0;
  for (const auto& [k, v] : summary.at("outcomes").items()) total += v.get<int>();
  EXPECT_EQ(total, 6);
  int coherent = 0;
  for (int k = 0; k < 6; ++k) {
    Json doc = read_json_file(
        (dir / "out" / ("episode-" + std::to_string(k)) / "explanation.json").string());
    EXPECT_EQ(doc.at("index"), k);
    EXPECT_EQ(summary["rows"][static_cast<size_t>(k)]["outcome"], doc["final"]["outcome"]);
    coherent += doc["final"]["coherent"].get<bool>() ? 1 : 0;
  }
  EXPECT_EQ(summary.at("coherent"), coherent);
  std::string html = read_file(dir / "out" / "summary.html");
  EXPECT_NE(html.find("episode-5/explanation.html"), std::string::npos);
  r = run_cohex("explain --all --index 2 --episode " + shell_quote(few.string()) + " --model " +
                shell_quote(model_dir().string()) + " --out " + shell_quote((dir / "o2").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

TEST(ExplainIntegration, BadInputExitsTwo) {
  fs::path dir = testing::make_temp_dir("explain-bad");
  auto r = explain(1000, dir / "out");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("out of range"), std::string::npos) << r.output;
  // A missing field names the file, the episode and the field.
  Json episodes = read_json_file(episodes_file().string());
  Json one = episodes[0];
  one.erase("observations");
  fs::path bad = dir / "bad.json";
  write_file_atomic(bad, Json::array({one}).dump());
  r = run_cohex("explain --episode " + shell_quote(bad.string()) + " --model " +
                shell_quote(model_dir().string()) + " --out " + shell_quote((dir / "o").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.json: episode 0: field \"observations\" is missing"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "o"));
  // A model whose labels are LABEL_0.. cannot say ⊨ / ⊭ / ⊥.
  r = run_cohex("explain --episode " + shell_quote(episodes_file().string()) + " --model " +
                shell_quote((testing::fixtures_dir() / "bert-tiny").string()) + " --out " +
                shell_quote((dir / "o").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("coherence"), std::string::npos) << r.output;
  r = explain(0, dir / "o", model_dir(), "--min-margin 1.5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--min-margin"), std::string::npos) << r.output;
  r = run_cohex("explain --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* opt : {"--episode", "--max-length", "--min-margin", "--attempts", "--every-step",
                          "--no-single-part", "--before-failure-only"}) {
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt;
  }
}

// Measures, in the page itself, every piece of text (its box, or its <text> element's in an
// SVG) against the viewport and against every ancestor box that clips (overflow not visible),
// each SVG's drawn size against its own (so a shrunk figure fails), the table against its
// scroll box, and the page's sideways scroll; writes what fails into <pre id="cohex-check">
// for --dump-dom.
const char* const kMeasureScript = R"js(<script>
(function () {
  var W = document.documentElement.clientWidth, fails = [], n = 0;
  function outside(r, c) {
    return r.left < c.left - 0.5 || r.right > c.right + 0.5 || r.top < c.top - 0.5 ||
        r.bottom > c.bottom + 0.5;
  }
  var walk = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT), t;
  while ((t = walk.nextNode())) {
    var el = t.parentElement;
    if (!t.textContent.trim() || el.closest('script,style,title')) continue;
    var r;
    if (el.closest('svg')) {
      r = el.closest('text').getBoundingClientRect();
    } else {
      var range = document.createRange();
      range.selectNodeContents(t);
      r = range.getBoundingClientRect();
    }
    if (r.width == 0 && r.height == 0) continue;
    n++;
    var bad = r.left < -0.5 || r.right > W + 0.5;
    for (var p = el.parentElement; p; p = p.parentElement) {
      var cs = getComputedStyle(p);
      if ((cs.overflowX != 'visible' || cs.overflowY != 'visible') && p != document.body &&
          outside(r, p.getBoundingClientRect())) bad = true;
    }
    if (bad) fails.push('clipped: ' + t.textContent.trim().slice(0, 50) + ' [' +
                        Math.round(r.left) + ', ' + Math.round(r.right) + ']');
  }
  document.querySelectorAll('svg[viewBox]').forEach(function (s) {
    var w = parseFloat(s.getAttribute('width')), r = s.getBoundingClientRect();
    if (Math.abs(r.width - w) > 0.5) fails.push('svg drawn at ' + (r.width / w).toFixed(2));
  });
  document.querySelectorAll('table').forEach(function (tb) {
    var r = tb.getBoundingClientRect();
    if (outside(r, tb.parentElement.getBoundingClientRect()) || r.right > W + 0.5)
      fails.push('table cut off at ' + Math.round(r.right));
  });
  if (document.documentElement.scrollWidth > W)
    fails.push('page scrolls sideways: ' + document.documentElement.scrollWidth);
  var pre = document.createElement('pre');
  pre.id = 'cohex-check';
  pre.textContent = 'viewport ' + W + ' texts ' + n + '\n' + fails.join('\n');
  document.body.appendChild(pre);
})();
</script>
)js";

std::string chromium(const fs::path& dir, const std::string& args, const fs::path& page) {
  return "cd " + shell_quote(dir.string()) + " && HOME=" + shell_quote(dir.string()) +
         " timeout 120 chromium --headless --no-sandbox --disable-gpu --hide-scrollbars "
         "--user-data-dir=" +
         shell_quote((dir / "profile").string()) + " " + args + " " +
         shell_quote("file://" + fs::absolute(page).string());
}

// The episode whose plan has the longest step text, so that wrapping is exercised.
int longest_step_episode() {
  Json episodes = read_json_file(episodes_file().string());
  size_t best = 0, longest = 0;
  for (size_t k = 0; k < episodes.size(); ++k) {
    for (const auto& s : episodes[k]["plan"]) {
      size_t len = s["text"].get<std::string>().size();
      if (len > longest) {
        longest = len;
        best = k;
      }
    }
  }
  return static_cast<int>(best);
}

// Chromium comes with scripts/bootstrap.sh, so a missing browser is a failure, not a skip. One
// explain run (the fallback path: the longest texts and most classifications), measured at
// 800, 1000 and 1400 px, and a screenshot at 1400.
TEST(ExplainIntegration, HtmlFitsEveryWidthInHeadlessChromium) {
  ASSERT_EQ(std::system("command -v chromium >/dev/null 2>&1"), 0)
      << "chromium is not installed (scripts/bootstrap.sh installs Debian's chromium)";
  fs::path dir = testing::make_temp_dir("explain-chromium");
  const int index = longest_step_episode();
  const fs::path model = relabelled_model("neutral");
  auto r = explain(index, dir / "out", model);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string svg = read_file(dir / "out" / "explanation.svg");
  std::string root;
  EXPECT_EQ(testing::xml_well_formedness_error(svg, &root), "");
  EXPECT_EQ(root, "svg");
  std::string html = read_file(dir / "out" / "explanation.html");
  // Well-formed XML after the HTML doctype.
  EXPECT_EQ(testing::xml_well_formedness_error(html.substr(html.find('\n') + 1), &root), "");
  EXPECT_EQ(root, "html");
  // The header names the model, the episode file and the index; step texts are whole.
  EXPECT_NE(html.find("episode file " + episodes_file().string()), std::string::npos);
  EXPECT_NE(html.find("index " + std::to_string(index)), std::string::npos);
  EXPECT_NE(html.find("model " + model.string()), std::string::npos);
  EXPECT_EQ(svg.find("…"), std::string::npos);
  // A copy of the page that measures itself.
  fs::path page = dir / "measured.html";
  write_file_atomic(page,
                    html.substr(0, html.rfind("</body>")) + kMeasureScript + "</body>\n</html>\n");
  for (int width : {800, 1000, 1400}) {
    SCOPED_TRACE("width " + std::to_string(width));
    fs::path dom = dir / ("dom-" + std::to_string(width) + ".html");
    std::string cmd =
        chromium(dir, "--dump-dom --window-size=" + std::to_string(width) + ",1000", page) + " >" +
        shell_quote(dom.string()) + " 2>" + shell_quote((dir / "chromium.log").string());
    ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(dir / "chromium.log");
    std::string out = read_file(dom);
    size_t at = out.find("<pre id=\"cohex-check\">");
    ASSERT_NE(at, std::string::npos) << "the measuring script did not run";
    at += 22;
    std::string report = out.substr(at, out.find("</pre>", at) - at);
    std::cout << "[ explain ] " << width << " px: " << report.substr(0, report.find('\n')) << "\n";
    std::string first = "viewport " + std::to_string(width) + " texts ";
    ASSERT_EQ(report.rfind(first, 0), 0u) << report;
    EXPECT_GT(std::stoi(report.substr(first.size())), 60) << report;  // the page was measured
    EXPECT_EQ(report.substr(report.find('\n') + 1), "") << "at " << width << " px";
  }
  fs::path png = dir / "shot.png";
  std::string cmd =
      chromium(dir, "--screenshot=" + shell_quote(png.string()) + " --window-size=1400,900",
               dir / "out" / "explanation.html") +
      " >" + shell_quote((dir / "chromium.log").string()) + " 2>&1";
  int rc = std::system(cmd.c_str());
  ASSERT_EQ(rc, 0) << "chromium failed: " << read_file(dir / "chromium.log");
  ASSERT_TRUE(fs::exists(png)) << read_file(dir / "chromium.log");
  std::string bytes = read_file(png);
  ASSERT_GT(bytes.size(), 1000u);
  auto info = explain::testing::decode_png(bytes);
  ASSERT_EQ(info.error, "");
  EXPECT_EQ(info.width, 1400u);
  EXPECT_EQ(info.height, 900u);
  // Text, boxes and coloured markers: far more than the one colour of a blank page.
  EXPECT_GT(info.distinct_colours, 20u);
  if (const char* keep = std::getenv("COHEX_KEEP_SCREENSHOT"))
    fs::copy_file(png, keep, fs::copy_options::overwrite_existing);
}

// Explains episodes `first`.. of the generated file with --all (a file of `count` of them).
testing::CommandResult explain_all(const fs::path& dir,
                                   const fs::path& model,
                                   size_t count,
                                   size_t first = 0) {
  Json episodes = read_json_file(episodes_file().string());
  Json some = Json::array();
  for (size_t k = first; k < first + count; ++k) some.push_back(episodes[k]);
  fs::path file = dir / "some.json";
  write_file_atomic(file, some.dump());
  return run_cohex("explain --all --episode " + shell_quote(file.string()) + " --model " +
                   shell_quote(model.string()) + " --out " + shell_quote((dir / "out").string()));
}

// A model that answers 0.325 / 0.350 / 0.326 whatever it reads: explain and explain --all say
// on stderr, in explanation.json and on the pages that it has not learnt the task, and what
// to do; the fixture's random model, whose answers vary, gets no such warning.
TEST(TrustAtTheSeams, ExplainWarnsWhenTheModelIsDegenerate) {
  const fs::path dir = testing::make_temp_dir("explain-degenerate");
  const fs::path model = constant_model();
  auto r = explain(0, dir / "one", model, "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string said = "explain: warning: the model is degenerate: it answered ⊨ (E) with";
  EXPECT_NE(r.output.find(said), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("P(⊥) 0.325, P(⊨) 0.350, P(⊭) 0.326"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("it has not learnt the task"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("train longer or check its data"), std::string::npos) << r.output;
  // The one-line verdict is no firmer than the pages'.
  EXPECT_NE(r.output.find("(classifier: E, uncertain: margin 0.024 < 0.1)"), std::string::npos)
      << r.output;
  Json doc = read_json_file((dir / "one" / "explanation.json").string());
  ASSERT_TRUE(doc.at("model_warning").is_string());
  EXPECT_FALSE(doc["base"]["certain"].get<bool>());
  const std::string html = read_file(dir / "one" / "explanation.html");
  EXPECT_NE(html.find("<p class=\"warning\"><b>Warning</b>: the model is degenerate"),
            std::string::npos);
  EXPECT_NE(html.find("uncertain (margin 0.02 &lt; 0.1), leaning ⊨ at the failure step"),
            std::string::npos);
  EXPECT_NE(read_file(dir / "one" / "explanation.svg").find("Warning: the model is degenerate"),
            std::string::npos);

  r = explain_all(dir, model, 3);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(said), std::string::npos) << r.output;
  Json summary = read_json_file((dir / "out" / "summary.json").string());
  ASSERT_TRUE(summary.at("model_warning").is_string());
  EXPECT_NE(read_file(dir / "out" / "summary.html").find("<b>Warning</b>: the model is degenerate"),
            std::string::npos);
  for (int k = 0; k < 3; ++k) {
    const fs::path page = dir / "out" / ("episode-" + std::to_string(k)) / "explanation.html";
    EXPECT_NE(read_file(page).find("the model is degenerate"), std::string::npos) << k;
  }

  // The random fixture's answers vary (by about 0.1 around their means over these episodes).
  const fs::path random = dir / "random";
  fs::create_directories(random);
  r = explain_all(random, model_dir(), 3);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  EXPECT_TRUE(
      read_json_file((random / "out" / "summary.json").string()).at("model_warning").is_null());
  EXPECT_TRUE(read_json_file((random / "out" / "episode-0" / "explanation.json").string())
                  .at("model_warning")
                  .is_null());
}

// Every piece of text of explanation.html and of --all's summary.html, laid out by headless
// Chromium at 800 and 1280 px, clear of every other (tests/text_overlap.h); first a page made to
// overlap, so that the check is seen to catch it.
TEST(TrustAtTheSeams, ExplanationPagesHaveNoOverlappingText) {
  if (!testing::chromium_available()) {
    GTEST_SKIP() << "chromium is not installed (scripts/bootstrap.sh installs Debian's chromium); "
                    "the text-overlap check needs it";
  }
  const fs::path dir = testing::make_temp_dir("explain-overlap");
  const fs::path control = dir / "overlapping.html";
  write_file_atomic(
      control,
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"></head><body>\n"
      "<div style=\"position:relative;height:80px\">"
      "<span style=\"position:absolute;left:10px;top:10px\">first overlapping text</span>"
      "<span style=\"position:absolute;left:30px;top:14px\">second overlapping text</span>"
      "<span style=\"position:absolute;left:10px;top:50px\">text standing alone</span></div>\n"
      "<svg width=\"300\" height=\"60\"><text x=\"10\" y=\"20\" font-size=\"14\">svg one</text>"
      "<text x=\"20\" y=\"24\" font-size=\"14\">svg two</text>"
      "<text x=\"200\" y=\"50\" font-size=\"14\">svg apart</text></svg>\n</body></html>\n");
  const testing::TextOverlapReport caught = testing::text_overlap_report(control, 800);
  EXPECT_EQ(caught.width, 800);
  EXPECT_EQ(caught.texts, 6);
  ASSERT_EQ(caught.overlaps.size(), 2u) << testing::describe(caught.overlaps);
  EXPECT_EQ(caught.overlaps[0].a.text, "first overlapping text");
  EXPECT_EQ(caught.overlaps[0].b.text, "second overlapping text");
  EXPECT_EQ(caught.overlaps[1].a.text, "svg one");
  EXPECT_EQ(caught.overlaps[1].b.text, "svg two");

  // The fallback path with the longest step texts, and a degenerate model's pages (the
  // warning, the uncertain verdicts), one episode and --all's summary.
  const fs::path long_texts = dir / "long";
  auto r = explain(longest_step_episode(), long_texts, relabelled_model("neutral"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = explain_all(dir, constant_model(), 3);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const fs::path& page :
       {long_texts / "explanation.html", dir / "out" / "episode-0" / "explanation.html",
        dir / "out" / "summary.html"}) {
    for (int width : {800, 1280}) {
      SCOPED_TRACE(page.string() + " at " + std::to_string(width) + " px");
      const testing::TextOverlapReport report = testing::text_overlap_report(page, width);
      std::cout << "[ overlap ] " << page.parent_path().filename().string() << "/"
                << page.filename().string() << " " << width << " px: " << report.texts << " texts, "
                << report.overlaps.size() << " overlapping pairs\n";
      EXPECT_EQ(report.width, width);
      EXPECT_GT(report.texts, 20);  // the page was measured
      EXPECT_TRUE(report.overlaps.empty()) << testing::describe(report.overlaps);
    }
  }
}

}  // namespace
}  // namespace cohex
