// Report subsets, report.json / report.md, predictions files and the SVG charts.

#include "eval/report.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "core/json_fields.h"
#include "eval/paper_numbers.h"
#include "eval/predictions_file.h"
#include "eval/svg.h"
#include "tests/testing.h"
#include "tests/xml_check.h"

namespace cohex::eval {
namespace {

PairRecord row(const std::string& task_id,
               const std::string& task_type,
               const std::string& premise_type,
               const std::string& label) {
  return {task_id, task_type, premise_type, "premise of " + task_id, "hypothesis", label};
}

// Six rows: t1 and t3 have both pairs (triplets), t2 and t4 one pair each; make salad, warm water
// and store egg are the default unseen task types.
struct Fixture {
  std::vector<PairRecord> data = {
      row("t1", "boil water", "plan", "E"), row("t1", "boil water", "observation", "N"),
      row("t2", "make salad", "plan", "C"), row("t3", "warm water", "observation", "N"),
      row("t3", "warm water", "plan", "N"), row("t4", "store egg", "plan", "E"),
  };
  std::vector<Coherence> predicted = {Coherence::kE, Coherence::kC, Coherence::kC,
                                      Coherence::kN, Coherence::kE, Coherence::kN};
};

std::vector<Coherence> pick(const std::vector<Coherence>& v, const std::vector<int>& idx) {
  std::vector<Coherence> out;
  for (int i : idx) out.push_back(v[i]);
  return out;
}

std::vector<Coherence> gold_of(const std::vector<PairRecord>& d, const std::vector<int>& idx) {
  std::vector<Coherence> out;
  for (int i : idx) out.push_back(*parse_coherence(d[i].label));
  return out;
}

void expect_same(const Metrics& a, const Metrics& b) {
  EXPECT_EQ(a.n, b.n);
  EXPECT_EQ(a.accuracy, b.accuracy);
  EXPECT_EQ(a.macro_f1, b.macro_f1);
  EXPECT_EQ(a.weighted_f1, b.weighted_f1);
  EXPECT_EQ(a.confusion, b.confusion);
  for (int c = 0; c < kNumCoherence; ++c) {
    EXPECT_EQ(a.per_class[c].precision, b.per_class[c].precision);
    EXPECT_EQ(a.per_class[c].recall, b.per_class[c].recall);
    EXPECT_EQ(a.per_class[c].f1, b.per_class[c].f1);
    EXPECT_EQ(a.per_class[c].support, b.per_class[c].support);
  }
}

TEST(Evaluate, SubsetsSelectTheRightRows) {
  Fixture f;
  EvalResult r = evaluate(f.data, f.predicted);
  // The paper's subsets, then the two sources (no training data given: no `novel`; no
  // counterfactual task_id: no family).
  std::vector<std::string> want = kSubsetNames;
  want.insert(want.end(), {"source:robofail", "source:counterfactual"});
  EXPECT_EQ(r.subset_names(), want);
  EXPECT_EQ(r.subset("source:robofail").n, 6);
  EXPECT_EQ(r.subset("source:counterfactual").n, 0);
  EXPECT_FALSE(r.has_subset("novel"));
  EXPECT_EQ(r.subset("all").n, 6);
  EXPECT_EQ(r.subset("plan").n, 4);
  EXPECT_EQ(r.subset("observation").n, 2);
  EXPECT_EQ(r.subset("unseen").n, 4);
  EXPECT_EQ(r.subset("triplet").n, 2);
  std::vector<int> all = {0, 1, 2, 3, 4, 5}, plan = {0, 2, 4, 5}, obs = {1, 3},
                   unseen = {2, 3, 4, 5};
  expect_same(r.subset("all"), compute_metrics(gold_of(f.data, all), pick(f.predicted, all)));
  expect_same(r.subset("plan"), compute_metrics(gold_of(f.data, plan), pick(f.predicted, plan)));
  expect_same(r.subset("observation"),
              compute_metrics(gold_of(f.data, obs), pick(f.predicted, obs)));
  expect_same(r.subset("unseen"),
              compute_metrics(gold_of(f.data, unseen), pick(f.predicted, unseen)));
  EXPECT_EQ(r.subset("all").accuracy, 3.0 / 6.0);
  EXPECT_EQ(r.macro_f1(), r.subset("all").macro_f1);
  EXPECT_THROW(r.subset("nope"), std::out_of_range);
}

TEST(Evaluate, TripletComposesGoldAndPredictionByThePapersRule) {
  Fixture f;
  EvalResult r = evaluate(f.data, f.predicted);
  // t1: gold compose(E, N) = E, predicted compose(E, C) = C.
  // t3: gold compose(N, N) = N, predicted compose(N, E) = E.
  ConfusionMatrix expected{};
  expected[static_cast<int>(Coherence::kE)][static_cast<int>(Coherence::kC)] = 1;
  expected[static_cast<int>(Coherence::kN)][static_cast<int>(Coherence::kE)] = 1;
  EXPECT_EQ(r.subset("triplet").confusion, expected);
  EXPECT_EQ(r.subset("triplet").accuracy, 0.0);
}

TEST(Evaluate, TaskIdWithTwoPairsOfOneTypeIsNoTriplet) {
  std::vector<PairRecord> data = {row("a", "boil water", "plan", "C"),
                                  row("a", "boil water", "plan", "C")};
  EvalResult r = evaluate(data, {Coherence::kC, Coherence::kC});
  EXPECT_EQ(r.subset("triplet").n, 0);
  EXPECT_EQ(r.subset("observation").n, 0);
  EXPECT_EQ(r.subset("observation").macro_f1, 0.0);
}

// report.json: an empty subset has null scores, and reads back as n = 0.
TEST(Evaluate, EmptySubsetsHaveNullScoresAndReadBack) {
  std::vector<PairRecord> data = {row("a", "boil water", "plan", "C"),
                                  row("b", "boil water", "plan", "E")};
  const EvalResult r = evaluate(data, {Coherence::kC, Coherence::kN});
  const OrderedJson j = report_json(r);
  EXPECT_TRUE(j["subsets"]["observation"]["macro_f1"].is_null());
  EXPECT_TRUE(j["subsets"]["observation"]["per_class"]["C"]["recall"].is_null());
  EXPECT_EQ(j["subsets"]["observation"]["per_class"]["C"]["support"], 0);
  EXPECT_DOUBLE_EQ(j["subsets"]["plan"]["accuracy"].get<double>(), 0.5);
  const EvalResult back = parse_report_json(Json::parse(j.dump()), "report.json");
  EXPECT_EQ(back.subset("observation").n, 0);
  EXPECT_EQ(back.subset("observation").macro_f1, 0.0);
  expect_same(back.subset("plan"), r.subset("plan"));
}

TEST(Evaluate, UnseenTaskTypesAreConfigurable) {
  Fixture f;
  EvalOptions o;
  o.unseen_task_types = {"boil water"};
  EvalResult r = evaluate(f.data, f.predicted, o);
  EXPECT_EQ(r.subset("unseen").n, 2);
  expect_same(r.subset("unseen"),
              compute_metrics(gold_of(f.data, {0, 1}), pick(f.predicted, {0, 1})));
}

TEST(Evaluate, SizeMismatchAndBadGoldAreUserErrors) {
  Fixture f;
  f.predicted.pop_back();
  EXPECT_THROW(evaluate(f.data, f.predicted), UserError);
  Fixture g;
  g.data[2].label = "X";
  try {
    evaluate(g.data, g.predicted);
    FAIL() << "expected UserError";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("data row 3"), std::string::npos) << e.what();
  }
}

TEST(ReportJson, HasTheIssueSchemaAndRoundTrips) {
  Fixture f;
  EvalResult r = evaluate(f.data, f.predicted);
  OrderedJson j = report_json(r);
  ASSERT_EQ(j.size(), 1u);
  const OrderedJson& subsets = j.at("subsets");
  std::vector<std::string> names;
  for (auto it = subsets.begin(); it != subsets.end(); ++it) names.push_back(it.key());
  EXPECT_EQ(names, r.subset_names());
  const OrderedJson& all = subsets.at("all");
  std::vector<std::string> keys;
  for (auto it = all.begin(); it != all.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"n", "accuracy", "macro_f1", "weighted_f1", "per_class",
                                            "confusion"}));
  EXPECT_EQ(all.at("n"), 6);
  EXPECT_EQ(all.at("confusion").at("labels"), OrderedJson({"C", "E", "N"}));
  // Row gold C (row 2 of the data), predicted C.
  EXPECT_EQ(all.at("confusion").at("matrix").at(0).at(0), 1);
  for (const char* c : {"C", "E", "N"}) {
    const OrderedJson& pc = all.at("per_class").at(c);
    EXPECT_EQ(pc.size(), 4u);
    EXPECT_TRUE(pc.at("support").is_number_integer());
    EXPECT_TRUE(pc.at("f1").is_number());
  }
  EvalResult back = parse_report_json(Json::parse(j.dump()), "report.json");
  EXPECT_EQ(back.subset_names(), r.subset_names());
  for (const std::string& name : r.subset_names()) {
    SCOPED_TRACE(name);
    expect_same(back.subset(name), r.subset(name));
  }
  Json broken = Json::parse(j.dump());
  broken["subsets"]["plan"].erase("macro_f1");
  EXPECT_THROW(parse_report_json(broken, "report.json"), UserError);
}

// Hand-computed leakage and source subsets: two RoboFail pairs, four counterfactual pairs of
// two families; rows 0 and 3 are training pairs (premise and hypothesis both match), row 4
// matches a training premise with another hypothesis and so stays novel.
TEST(Evaluate, NovelSourceAndFamilySubsetsByHand) {
  std::vector<PairRecord> data = {
      {"rf-1_gt_exp", "boil water", "plan", "P0", "H0", "E"},
      {"rf-2_gt_exp", "boil water", "observation", "P1", "H1", "N"},
      {"heatPotato-a-autogen_wrong_order_c", "heat potato", "plan", "P2", "H2", "C"},
      {"heatPotato-a-autogen_wrong_order_c", "heat potato", "observation", "P3", "H2", "N"},
      {"boilWater-b-autogen_dropped_e", "boil water", "plan", "P4", "H9", "N"},
      {"boilWater-b-autogen_dropped_e", "boil water", "observation", "P5", "H4", "E"},
  };
  std::vector<Coherence> predicted = {Coherence::kE, Coherence::kE, Coherence::kC,
                                      Coherence::kN, Coherence::kE, Coherence::kE};
  EvalOptions o;
  o.training_pairs = PairKeys{{"P0", "H0"}, {"P3", "H2"}, {"P4", "H4"}};
  EvalResult r = evaluate(data, predicted, o);
  std::vector<std::string> want = kSubsetNames;
  // Families in name order, _e before _c.
  want.insert(want.end(), {"novel", "source:robofail", "source:counterfactual", "family:dropped_e",
                           "family:wrong_order_c"});
  EXPECT_EQ(r.subset_names(), want);
  auto check = [&](const std::string& name, const std::vector<int>& rows) {
    SCOPED_TRACE(name);
    expect_same(r.subset(name), compute_metrics(gold_of(data, rows), pick(predicted, rows)));
  };
  check("novel", {1, 2, 4, 5});
  check("source:robofail", {0, 1});
  check("source:counterfactual", {2, 3, 4, 5});
  check("family:dropped_e", {4, 5});
  check("family:wrong_order_c", {2, 3});
  // By hand: novel gold N, C, N, E vs predicted E, C, E, E → C and E perfect-ish, N missed.
  const Metrics& novel = r.subset("novel");
  EXPECT_EQ(novel.n, 4);
  EXPECT_DOUBLE_EQ(novel.accuracy, 0.5);
  EXPECT_DOUBLE_EQ(novel.of(Coherence::kC).f1, 1.0);
  EXPECT_DOUBLE_EQ(novel.of(Coherence::kE).f1, 0.5);  // P = 1/3, R = 1
  EXPECT_DOUBLE_EQ(novel.of(Coherence::kN).f1, 0.0);
  EXPECT_DOUBLE_EQ(novel.macro_f1, 0.5);
  // An empty training set makes every pair novel.
  o.training_pairs = PairKeys{};
  EXPECT_EQ(evaluate(data, predicted, o).subset("novel").n, 6);
}

TEST(Evaluate, SubsetsMatchScikitLearnGolden) {
  Json doc =
      read_json_file((cohex::testing::source_dir() / "eval/testdata/subset_report.json").string());
  std::vector<PairRecord> data;
  for (const Json& r : doc.at("data")) {
    data.push_back({r.at("task_id"), r.at("task_type"), r.at("premise_type"), r.at("premise"),
                    r.at("hypothesis"), r.at("label")});
  }
  std::vector<Coherence> predicted;
  for (char c : doc.at("predicted").get<std::string>()) {
    predicted.push_back(*parse_coherence(std::string(1, c)));
  }
  EvalOptions o;
  o.training_pairs = PairKeys{};
  for (const Json& t : doc.at("training_pairs")) o.training_pairs->emplace(t.at(0), t.at(1));
  EvalResult r = evaluate(data, predicted, o);
  const Json& golden = doc.at("subsets");
  ASSERT_GE(golden.size(), 10u);
  size_t extra = 0;
  for (const std::string& name : r.subset_names()) {
    if (std::find(kSubsetNames.begin(), kSubsetNames.end(), name) == kSubsetNames.end()) ++extra;
  }
  EXPECT_EQ(extra, golden.size());  // no subset more or less than scikit-learn's side
  constexpr double kTol = 1e-12;
  for (const auto& item : golden.items()) {
    SCOPED_TRACE(item.key());
    ASSERT_TRUE(r.has_subset(item.key()));
    const Metrics& m = r.subset(item.key());
    const Json& g = item.value();
    EXPECT_EQ(m.n, g.at("n").get<long long>());
    EXPECT_NEAR(m.accuracy, g.at("accuracy").get<double>(), kTol);
    EXPECT_NEAR(m.macro_f1, g.at("macro_f1").get<double>(), kTol);
    EXPECT_NEAR(m.weighted_f1, g.at("weighted_f1").get<double>(), kTol);
    for (Coherence k : {Coherence::kC, Coherence::kE, Coherence::kN}) {
      const Json& pc = g.at("per_class").at(to_string(k));
      EXPECT_NEAR(m.of(k).precision, pc.at("precision").get<double>(), kTol) << to_string(k);
      EXPECT_NEAR(m.of(k).recall, pc.at("recall").get<double>(), kTol) << to_string(k);
      EXPECT_NEAR(m.of(k).f1, pc.at("f1").get<double>(), kTol) << to_string(k);
    }
    for (int gi = 0; gi < kNumCoherence; ++gi) {
      for (int p = 0; p < kNumCoherence; ++p) {
        EXPECT_EQ(m.confusion[gi][p], g.at("confusion").at("matrix").at(gi).at(p).get<long long>());
      }
    }
  }
}

// One RoboFail training pair and one novel counterfactual pair, evaluated with `novel`.
EvalResult two_source_result(bool with_training = true) {
  std::vector<PairRecord> data = {
      {"rf-1_gt_exp", "boil water", "plan", "P0", "H0", "E"},
      {"boilWater-b-autogen_dropped_e", "boil water", "plan", "P4", "H9", "N"},
  };
  EvalOptions o;
  if (with_training) o.training_pairs = PairKeys{{"P0", "H0"}};
  return evaluate(data, {Coherence::kE, Coherence::kN}, o);
}

TEST(ReportJson, ExtraSubsetsRoundTripAndUnknownOnesAreRefused) {
  EvalResult r = two_source_result();
  Json j = Json::parse(report_json(r).dump());  // Json sorts keys: order must be restored
  EvalResult back = parse_report_json(j, "report.json");
  EXPECT_EQ(back.subset_names(), r.subset_names());
  expect_same(back.subset("novel"), r.subset("novel"));
  j["subsets"]["family-typo"] = j["subsets"]["novel"];
  EXPECT_NE(testing::user_error_of([&] {
              parse_report_json(j, "report.json");
            }).find("unknown subset \"family-typo\""),
            std::string::npos);
}

TEST(ReportMarkdown, ListsTheExtraSubsets) {
  EvalResult r = two_source_result();
  ReportInfo info;
  info.training_source = "train.csv";
  std::string md = report_markdown(r, info);
  EXPECT_NE(md.find("| novel | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| family:dropped\\_e | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("`train.csv`"), std::string::npos);
  EXPECT_LT(md.find("Table IV"), md.find("| novel |"));
  EvalResult without = two_source_result(/*with_training=*/false);
  EXPECT_NE(report_markdown(without, info).find("`novel` is not reported"), std::string::npos);
}

TEST(ReportMarkdown, ShowsPaperTablesBesideOurs) {
  Fixture f;
  EvalResult r = evaluate(f.data, f.predicted);
  ReportInfo info;
  info.system_name = "Ours";
  info.paper_split = true;  // the paper's rows are printed beside the paper's test split only
  std::string md = report_markdown(r, info);
  for (const char* s :
       {"Table I", "Table II", "Table III", "Table IV", "Triplet level",
        "RoBERTa-large-MNLI (paper)", "| Ours (paper) | 0.87 | 0.85 | 0.91 | 0.87 |",
        "| DeBERTa-v3-base (paper) | 0.32 | 0.36 | 0.49 | 0.39 |", "Δ this run − paper Ours",
        "Pramanick & Rossi, IROS 2024"}) {
    EXPECT_NE(md.find(s), std::string::npos) << s;
  }
  const Metrics& all = r.subset("all");
  std::string our_row =
      fmt::format("| **Ours** (this run) | {:.2f} | {:.2f} | {:.2f} | {:.2f} |",
                  all.per_class[0].f1, all.per_class[1].f1, all.per_class[2].f1, all.macro_f1);
  EXPECT_NE(md.find(our_row), std::string::npos) << our_row << "\n" << md;
  info.system_name = "my-model";
  EXPECT_EQ(report_markdown(r, info).find("Δ this run"), std::string::npos);
}

TEST(PaperNumbers, TablesAsPublished) {
  ASSERT_EQ(paper_tables().size(), 4u);
  EXPECT_EQ(paper_table_for("all")->rows.size(), 5u);
  EXPECT_EQ(paper_table_for("triplet"), nullptr);
  const PaperRow* bert = paper_row(*paper_table_for("unseen"), "BERT");
  ASSERT_NE(bert, nullptr);
  EXPECT_EQ(bert->f1[0], 0.24);
  EXPECT_EQ(bert->macro_f1, 0.30);
  EXPECT_EQ(paper_row(*paper_table_for("plan"), "Ours")->f1[2], 0.94);
}

TEST(PredictionsFile, ParsesAndChecksRows) {
  Fixture f;
  std::string text;
  for (size_t i = 0; i < f.data.size(); ++i) {
    text += "{\"label\": \"" + std::string(to_string(f.predicted[i])) + "\", \"task_id\": \"" +
            f.data[i].task_id + "\"" +
            (i % 2 ? ", \"premise_type\": \"" + f.data[i].premise_type + "\"" : "") + "}\n";
  }
  text += "\n\n";  // trailing blank lines are fine
  EXPECT_EQ(parse_predictions_jsonl(text, "p.jsonl", f.data), f.predicted);
  // What `cohex rules` adds (an unread pair is written as N with rule_read false).
  std::string rules;
  for (size_t i = 0; i < f.data.size(); ++i) {
    rules += "{\"label\": \"" + std::string(to_string(f.predicted[i])) +
             "\", \"rule_read\": " + (i % 2 ? "true" : "false") + ", \"rule_reason\": \"why\"}\n";
  }
  EXPECT_EQ(parse_predictions_jsonl(rules, "p.jsonl", f.data), f.predicted);
}

void expect_user_error(const std::string& text,
                       const std::vector<PairRecord>& data,
                       const std::string& needle) {
  try {
    parse_predictions_jsonl(text, "p.jsonl", data);
    ADD_FAILURE() << "expected UserError containing " << needle;
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(PredictionsFile, ErrorsNameTheLine) {
  std::vector<PairRecord> data = {row("a", "x", "plan", "E"), row("b", "x", "observation", "N")};
  expect_user_error("{\"label\": \"E\"}\n{\"label\": \"N\", \"task_id\": \"a\"}\n", data,
                    "p.jsonl: line 2: task_id \"a\" does not match");
  expect_user_error("{\"label\": \"E\", \"premise_type\": \"observation\"}\n{\"label\": \"N\"}\n",
                    data, "p.jsonl: line 1: premise_type");
  expect_user_error("{\"label\": \"E\"}\n", data, "p.jsonl: line 2: missing");
  expect_user_error("{\"label\": \"E\"}\n{\"label\": \"N\"}\n{\"label\": \"N\"}\n", data,
                    "p.jsonl: line 3: extra prediction");
  expect_user_error("{\"label\": \"entailment\"}\n{\"label\": \"N\"}\n", data,
                    "p.jsonl: line 1: field \"label\" must be one of E, N, C");
  expect_user_error("{\"label\": \"E\"}\n{\"label\": \"N\", \"lable\": 1}\n", data,
                    "p.jsonl: line 2");
  expect_user_error("{\"label\": \"E\"}\n{\"label\": \"N\"\n", data, "p.jsonl: line 2");
  expect_user_error("\n{\"label\": \"N\"}\n", data, "p.jsonl: line 1: empty line");
  expect_user_error("{\"task_id\": \"a\"}\n{\"label\": \"N\"}\n", data,
                    "p.jsonl: line 1: missing required key \"label\"");
  expect_user_error("[1]\n{\"label\": \"N\"}\n", data, "p.jsonl: line 1: expected a JSON object");
}

TEST(PredictionsFile, FormatThenParseRoundTrips) {
  Fixture f;
  std::vector<PredictionRow> rows;
  for (Coherence c : f.predicted) rows.push_back({c, std::array<double, 3>{0.2, 0.3, 0.5}});
  std::string text = format_predictions_jsonl(f.data, rows);
  EXPECT_EQ(parse_predictions_jsonl(text, "p.jsonl", f.data), f.predicted);
  EXPECT_NE(text.find("\"probs\":{\"C\":0.2,\"E\":0.3,\"N\":0.5}"), std::string::npos) << text;
}

TEST(Svg, ChartsAreWellFormedAndCarryTheNumbers) {
  Fixture f;
  EvalResult r = evaluate(f.data, f.predicted);
  const Metrics& all = r.subset("all");
  std::string root;
  std::string confusion = confusion_svg(all, "Confusion <all> & \"more\"");
  EXPECT_EQ(cohex::testing::xml_well_formedness_error(confusion, &root), "");
  EXPECT_EQ(root, "svg");
  EXPECT_NE(confusion.find("Confusion &lt;all&gt; &amp; &quot;more&quot;"), std::string::npos);
  EXPECT_NE(confusion.find(">Predicted<"), std::string::npos);
  EXPECT_NE(confusion.find(">Gold<"), std::string::npos);
  // Every cell's count is printed.
  for (const auto& g : all.confusion) {
    for (long long v : g) {
      EXPECT_NE(confusion.find(">" + std::to_string(v) + "</text>"), std::string::npos) << v;
    }
  }
  const PaperRow* ours = paper_row(*paper_table_for("all"), "Ours");
  std::string f1 = f1_svg(all, "sys<1>", ours, "paper: Ours", "F1");
  EXPECT_EQ(cohex::testing::xml_well_formedness_error(f1, &root), "");
  EXPECT_EQ(root, "svg");
  EXPECT_NE(f1.find(fmt::format(">{:.2f}</text>", all.macro_f1)), std::string::npos);
  EXPECT_NE(f1.find(">0.87</text>"), std::string::npos);  // the paper's macro-F1 bar
  EXPECT_NE(f1.find("sys&lt;1&gt;"), std::string::npos);
  std::string alone = f1_svg(all, "sys", nullptr, "", "F1");
  EXPECT_EQ(cohex::testing::xml_well_formedness_error(alone), "");
  EXPECT_EQ(alone.find("paper:"), std::string::npos);
}

TEST(XmlCheck, RejectsMalformedDocuments) {
  using cohex::testing::xml_well_formedness_error;
  EXPECT_EQ(xml_well_formedness_error("<a x=\"1\"><b/>t &amp; u</a>"), "");
  EXPECT_NE(xml_well_formedness_error("<a><b></a></b>"), "");
  EXPECT_NE(xml_well_formedness_error("<a>"), "");
  EXPECT_NE(xml_well_formedness_error("<a x=1/>"), "");
  EXPECT_NE(xml_well_formedness_error("<a>&nope;</a>"), "");
  EXPECT_NE(xml_well_formedness_error("<a/><b/>"), "");
  EXPECT_NE(xml_well_formedness_error("<a x=\"<\"/>"), "");
}

}  // namespace
}  // namespace cohex::eval
