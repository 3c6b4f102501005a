// Report subsets, report.json / report.md, predictions files and the SVG charts.

#include "eval/report.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "eval/paper_numbers.h"
#include "eval/predictions_file.h"
#include "eval/svg.h"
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
  ASSERT_EQ(r.subsets.size(), kSubsetNames.size());
  for (size_t i = 0; i < kSubsetNames.size(); ++i) EXPECT_EQ(r.subsets[i].name, kSubsetNames[i]);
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
  EXPECT_EQ(names, kSubsetNames);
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
  for (const std::string& name : kSubsetNames) {
    SCOPED_TRACE(name);
    expect_same(back.subset(name), r.subset(name));
  }
  Json broken = Json::parse(j.dump());
  broken["subsets"]["plan"].erase("macro_f1");
  EXPECT_THROW(parse_report_json(broken, "report.json"), UserError);
}

TEST(ReportMarkdown, ShowsPaperTablesBesideOurs) {
  Fixture f;
  EvalResult r = evaluate(f.data, f.predicted);
  ReportInfo info;
  info.system_name = "Ours";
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
