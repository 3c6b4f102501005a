// `cohex serve` on loopback with the tiny DeBERTa-v3 fixture: classify against `cohex predict`
// (bit-identical without batching, within float rounding with it), batching under concurrent
// clients, explain against `cohex explain`, health, the model's description and the OpenAPI
// document against what is served.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "data/pairs.h"
#include "serve/service.h"
#include "serve/test_fixtures_server.h"

namespace cohex::serve {
namespace {

namespace fs = std::filesystem;
using cohex::testing::run_cohex;
using cohex::testing::shell_quote;
using testing::get;
using testing::post_json;
using testing::Reply;
using testing::ServerProcess;
using testing::tiny_model;

// Pairs of several token lengths.
std::vector<Json> test_pairs() {
  std::vector<Json> pairs;
  for (int i = 0; i < 10; ++i) {
    pairs.push_back({{"premise", "The robot moved to the pot and picked up pot number " +
                                     std::to_string(i) + "."},
                     {"hypothesis", "The robot failed because the egg " + std::string(i, 'x') +
                                        " was on the pot."}});
  }
  return pairs;
}

// `cohex predict --batch-size 1` over the pairs: one JSON object per pair.
std::vector<Json> predict_one_by_one(const std::vector<Json>& pairs) {
  const fs::path dir = cohex::testing::make_temp_dir("serve-predict");
  std::string jsonl;
  for (const Json& p : pairs) jsonl += p.dump() + "\n";
  write_file_atomic(dir / "pairs.jsonl", jsonl);
  auto r = run_cohex("-q predict --batch-size 1 --model " + shell_quote(tiny_model().string()) +
                     " --data " + shell_quote((dir / "pairs.jsonl").string()) + " --out " +
                     shell_quote((dir / "out.jsonl").string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::vector<Json> out;
  for_each_json_line(read_file(dir / "out.jsonl"), "out",
                     [&](const Json& j, const std::string&) { out.push_back(j); });
  return out;
}

std::string classify_body(const std::vector<Json>& pairs) { return Json{{"pairs", pairs}}.dump(); }

// `threads` clients, each sending every pair once, alone, in its own order; the results by
// pair (results[pair][k]).
std::vector<std::vector<Json>> classify_concurrently(const ServerProcess& server,
                                                     const std::vector<Json>& pairs,
                                                     int threads) {
  std::vector<std::vector<Json>> results(pairs.size());
  std::mutex mutex;
  std::atomic<int> failures{0};
  std::vector<std::thread> clients;
  for (int t = 0; t < threads; ++t) {
    clients.emplace_back([&, t] {
      auto client = server.client();
      for (size_t k = 0; k < pairs.size(); ++k) {
        const size_t i = (k + static_cast<size_t>(t)) % pairs.size();
        auto r = post_json(*client, "/v1/classify", classify_body({pairs[i]}));
        if (r.status != 200) {
          ++failures;
          continue;
        }
        std::lock_guard<std::mutex> lock(mutex);
        results[i].push_back(r.json.at("results").at(0));
      }
    });
  }
  for (auto& c : clients) c.join();
  EXPECT_EQ(failures.load(), 0);
  return results;
}

TEST(ServeIntegration, WithoutBatchingClassifyEqualsPredictBitForBit) {
  const std::vector<Json> pairs = test_pairs();
  const std::vector<Json> want = predict_one_by_one(pairs);
  ASSERT_EQ(want.size(), pairs.size());
  ServerProcess server("--max-batch 1 --model " + shell_quote(tiny_model().string()));
  auto client = server.client();
  // Singly, then all in one request, then from 6 concurrent clients.
  for (size_t i = 0; i < pairs.size(); ++i) {
    auto r = post_json(*client, "/v1/classify", classify_body({pairs[i]}));
    ASSERT_EQ(r.status, 200) << r.body;
    const Json& got = r.json["results"][0];
    EXPECT_EQ(got["logits"], want[i]["logits"]) << "pair " << i;
    EXPECT_EQ(got["probs"], want[i]["probs"]) << "pair " << i;
    EXPECT_EQ(got["label"], want[i]["label"]) << "pair " << i;
    EXPECT_EQ(got["model_label"], want[i]["model_label"]) << "pair " << i;
  }
  auto all = post_json(*client, "/v1/classify", classify_body(pairs));
  ASSERT_EQ(all.status, 200) << all.body;
  for (size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(all.json["results"][i]["probs"], want[i]["probs"]) << "pair " << i;
  }
  auto concurrent = classify_concurrently(server, pairs, 6);
  for (size_t i = 0; i < pairs.size(); ++i) {
    ASSERT_EQ(concurrent[i].size(), 6u);
    for (const Json& got : concurrent[i]) EXPECT_EQ(got["probs"], want[i]["probs"]) << i;
  }
}

TEST(ServeIntegration, ConcurrentClientsShareBatchesWithinRounding) {
  const std::vector<Json> pairs = test_pairs();
  const std::vector<Json> want = predict_one_by_one(pairs);
  ASSERT_EQ(want.size(), pairs.size());
  // A long wait and one bucket for every length, so that concurrent pairs surely share passes.
  ServerProcess server(
      "--max-batch 16 --batch-wait always --max-wait-ms 30 --bucket-tokens 64 --model " +
      shell_quote(tiny_model().string()));
  auto results = classify_concurrently(server, pairs, 8);
  auto client = server.client();
  const std::string metrics = get(*client, "/metrics").body;
  const double batches = testing::metric_value(metrics, "cohex_batch_size_count");
  const double singles = testing::metric_value(metrics, "cohex_batch_size_bucket{le=\"1\"}");
  EXPECT_GT(batches, 0);
  EXPECT_LT(singles, batches) << "no forward pass held more than one pair:\n" << metrics;
  // The tolerance of `cohex predict`'s own batch sizes (tests/predict_integration_test.cpp):
  // a row's sums depend on its place in OpenBLAS's blocking (docs/serve.md, Batching).
  for (size_t i = 0; i < pairs.size(); ++i) {
    ASSERT_EQ(results[i].size(), 8u);
    for (const Json& got : results[i]) {
      EXPECT_EQ(got["label"], want[i]["label"]) << "pair " << i;
      for (const auto& [key, p] : want[i]["probs"].items()) {
        EXPECT_NEAR(got["probs"][key].get<double>(), p.get<double>(), 1e-5) << i << " " << key;
      }
    }
  }
}

TEST(ServeIntegration, HealthAndModel) {
  ServerProcess server("--model " + shell_quote(tiny_model().string()));
  auto client = server.client();
  EXPECT_EQ(get(*client, "/healthz").json["status"], "ok");
  auto ready = get(*client, "/readyz");
  EXPECT_EQ(ready.status, 200);
  EXPECT_EQ(ready.json["status"], "ready");
  auto model = get(*client, "/v1/model");
  ASSERT_EQ(model.status, 200);
  EXPECT_EQ(model.json["fingerprint"], ready.json["fingerprint"]);
  EXPECT_EQ(model.json["fingerprint"].get<std::string>().size(), 64u);
  EXPECT_EQ(model.json["labels"], Json({"entailment", "neutral", "contradiction"}));
  EXPECT_EQ(model.json["keys"], Json({"E", "N", "C"}));
  EXPECT_EQ(model.json["config"]["model_type"], "deberta-v2");
}

TEST(ServeIntegration, RulesFirstLabelsAsCohexRules) {
  // Generated pairs, which the rule checker reads (cohex's templates), and `cohex rules` on them.
  const fs::path dir = cohex::testing::make_temp_dir("serve-rules");
  const fs::path triplets = dir / "triplets.json";
  auto gen = run_cohex(
      "-q datagen --config " +
      shell_quote((cohex::testing::source_dir() / "configs/datagen/paper-cf.json").string()) +
      " --count 4 --out " + shell_quote(triplets.string()));
  ASSERT_EQ(gen.exit_code, 0) << gen.output;
  auto rules = run_cohex("-q rules --data " + shell_quote(triplets.string()) + " --out " +
                         shell_quote((dir / "rules.jsonl").string()));
  ASSERT_EQ(rules.exit_code, 0) << rules.output;
  std::vector<Json> want;
  for_each_json_line(read_file(dir / "rules.jsonl"), "rules",
                     [&](const Json& j, const std::string&) { want.push_back(j); });
  const std::vector<PairRecord> records = data::read_pairs_file(triplets.string());
  ASSERT_EQ(records.size(), want.size());
  Json pairs = Json::array();
  for (const PairRecord& p : records) {
    pairs.push_back(
        {{"premise", p.premise}, {"hypothesis", p.hypothesis}, {"premise_type", p.premise_type}});
  }
  ServerProcess server("--model " + shell_quote(tiny_model().string()));
  auto client = server.client();
  auto r = post_json(*client, "/v1/classify", Json{{"pairs", pairs}, {"rules_first", true}}.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  auto plain = post_json(*client, "/v1/classify", Json{{"pairs", pairs}}.dump());
  ASSERT_EQ(plain.status, 200) << plain.body;
  int read = 0;
  for (size_t i = 0; i < records.size(); ++i) {
    const Json& got = r.json["results"][i];
    EXPECT_EQ(got["rule_read"], want[i]["rule_read"]) << i;
    EXPECT_EQ(got["rule_reason"], want[i]["rule_reason"]) << i;
    EXPECT_EQ(got["fallback_label"], plain.json["results"][i]["label"]) << i;
    EXPECT_EQ(got["label"], got["rule_read"] == true ? want[i]["label"] : got["fallback_label"]);
    read += got["rule_read"] == true ? 1 : 0;
  }
  EXPECT_GT(read, 0) << "the rule checker read none of the generated pairs";
}

TEST(ServeIntegration, ExplainAnswersWhatCohexExplainWrites) {
  const fs::path dir = cohex::testing::make_temp_dir("serve-explain");
  const fs::path episodes = dir / "episodes.json";
  auto gen = run_cohex(
      "-q datagen --config " +
      shell_quote((cohex::testing::source_dir() / "configs/datagen/paper-cf.json").string()) +
      " --episodes --count 2 --out " + shell_quote(episodes.string()));
  ASSERT_EQ(gen.exit_code, 0) << gen.output;
  auto ex = run_cohex("-q explain --episode " + shell_quote(episodes.string()) +
                      " --index 1 --model " + shell_quote(tiny_model().string()) + " --out " +
                      shell_quote((dir / "out").string()));
  ASSERT_EQ(ex.exit_code, 0) << ex.output;
  Json want = read_json_file((dir / "out" / "explanation.json").string());
  const Json episode = read_json_file(episodes.string()).at(1);

  ServerProcess server("--model " + shell_quote(tiny_model().string()));
  auto client = server.client();
  auto r = post_json(*client, "/v1/explain", episode.dump());
  ASSERT_EQ(r.status, 200) << r.body;
  // The same document but for where the episode came from.
  for (const char* key : {"episode_file", "index"}) {
    want.erase(key);
    r.json.erase(key);
  }
  ASSERT_TRUE(r.json["episode"].is_object());
  EXPECT_EQ(r.json["episode"]["source"], "request");
  r.json["episode"].erase("source");
  want["episode"].erase("source");
  EXPECT_TRUE(r.json == want) << Json::diff(want, r.json).dump(1);
  auto svg = post_json(*client, "/v1/explain?format=svg", Json{{"episode", episode}}.dump());
  ASSERT_EQ(svg.status, 200);
  EXPECT_NE(svg.body.find("<svg"), std::string::npos);
  auto html = post_json(*client, "/v1/explain?format=html", episode.dump());
  ASSERT_EQ(html.status, 200);
  EXPECT_NE(html.body.find("<html"), std::string::npos);
  auto bad = post_json(*client, "/v1/explain?format=png", episode.dump());
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json["field"], "format");
  Json broken = episode;
  broken.erase("plan");
  auto missing = post_json(*client, "/v1/explain", broken.dump());
  EXPECT_EQ(missing.status, 400) << missing.body;
  EXPECT_NE(missing.json["error"].get<std::string>().find("plan"), std::string::npos)
      << missing.body;
}

// `schema`'s required fields, following a $ref into components.
std::vector<std::string> required_fields(const Json& doc, Json schema) {
  if (schema.contains("$ref")) {
    const std::string ref = schema["$ref"];  // "#/components/schemas/NAME"
    schema = doc["components"]["schemas"][ref.substr(ref.rfind('/') + 1)];
  }
  return schema.value("required", std::vector<std::string>{});
}

TEST(ServeIntegration, OpenApiDescribesEveryEndpointAndItsExamplesHold) {
  ServerProcess server("--model " + shell_quote(tiny_model().string()));
  auto client = server.client();
  auto r = get(*client, "/openapi.json");
  ASSERT_EQ(r.status, 200);
  const Json& doc = r.json;
  ASSERT_TRUE(doc.is_object()) << r.body.substr(0, 200);
  EXPECT_EQ(doc["openapi"].get<std::string>().substr(0, 2), "3.");
  // The route table and the document list the same endpoints.
  std::set<std::string> served, documented;
  for (const Route& route : routes()) served.insert(std::string(route.method) + " " + route.path);
  for (const auto& [path, methods] : doc["paths"].items()) {
    for (const auto& [method, op] : methods.items()) {
      std::string m = method;
      for (char& c : m) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      documented.insert(m + " " + path);
      // Each operation's example gets its first 2xx status and the fields it documents.
      std::string ok_status;
      for (const auto& [status, _] : op["responses"].items()) {
        if (status[0] == '2' && (ok_status.empty() || status < ok_status)) ok_status = status;
      }
      ASSERT_FALSE(ok_status.empty()) << m << " " << path;
      Reply reply;
      if (m == "GET") {
        reply = get(*client, path);
      } else {
        const Json example = op.contains("requestBody")
                                 ? op["requestBody"]["content"]["application/json"]["example"]
                                 : Json::object();
        reply = post_json(*client, path, example.dump());
      }
      SCOPED_TRACE(m + " " + path);
      EXPECT_EQ(std::to_string(reply.status), ok_status) << reply.body.substr(0, 300);
      const Json& content = op["responses"][ok_status]["content"];
      if (!content.contains("application/json")) continue;
      ASSERT_TRUE(reply.json.is_object()) << reply.body.substr(0, 300);
      for (const std::string& field : required_fields(doc, content["application/json"]["schema"])) {
        EXPECT_TRUE(reply.json.contains(field)) << "field " << field;
      }
    }
  }
  EXPECT_EQ(served, documented);
}

}  // namespace
}  // namespace cohex::serve
