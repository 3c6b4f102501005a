// `cohex serve`'s bounds and lifecycle on loopback with the tiny DeBERTa-v3 fixture: 400 with
// the field, 401, 413 (body, pairs), 503 with Retry-After, 504; SIGTERM with requests in
// flight (all answered, exit 0); SIGHUP and /v1/admin/reload under concurrent clients (none
// fails), and a broken folder keeps the old model serving.

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <thread>
#include <vector>

#include "serve/test_fixtures_server.h"

namespace cohex::serve {
namespace {

namespace fs = std::filesystem;
using cohex::testing::shell_quote;
using testing::get;
using testing::metric_value;
using testing::post_json;
using testing::Reply;
using testing::ServerProcess;
using testing::tiny_model;

std::string pair_body(int n) {
  Json pairs = Json::array();
  for (int i = 0; i < n; ++i) {
    pairs.push_back({{"premise", "The robot picked up the pot."},
                     {"hypothesis", "The pot is in the gripper " + std::to_string(i) + "."}});
  }
  return Json{{"pairs", pairs}}.dump();
}

TEST(ServeLifecycle, BadRequestsNameTheField) {
  ServerProcess server("--max-pairs 2 --max-body-bytes 2000 --model " +
                       shell_quote(tiny_model().string()));
  auto client = server.client();
  struct Case {
    std::string body;
    int status;
    std::string field;  // "" for null
  };
  const Case cases[] = {
      {"{\"pairs\": [", 400, ""},
      {"[1, 2]", 400, ""},
      {"{}", 400, "pairs"},
      {"{\"pairs\": {}}", 400, "pairs"},
      {"{\"pairs\": []}", 400, "pairs"},
      {"{\"pairs\": [7]}", 400, "pairs[0]"},
      {"{\"pairs\": [{\"premise\": \"a\"}]}", 400, "pairs[0].hypothesis"},
      {"{\"pairs\": [{\"premise\": 1, \"hypothesis\": \"b\"}]}", 400, "pairs[0].premise"},
      {"{\"pairs\": [{\"premise\": \"a\", \"hypothesis\": \"b\", \"x\": 1}]}", 400, "pairs[0].x"},
      {"{\"pairs\": [{\"premise\": \"a\", \"hypothesis\": \"b\"}], \"rules_first\": 1}", 400,
       "rules_first"},
      {std::string(100, '[') + std::string(100, ']'), 400, ""},
      {pair_body(3), 413, "pairs"},
      {"{\"pairs\": [{\"premise\": \"" + std::string(3000, 'a') + "\", \"hypothesis\": \"b\"}]}",
       413, ""},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.body.substr(0, 80));
    Reply r = post_json(*client, "/v1/classify", c.body);
    EXPECT_EQ(r.status, c.status) << r.body;
    ASSERT_TRUE(r.json.is_object()) << r.body;
    EXPECT_TRUE(r.json["error"].is_string() && !r.json["error"].get<std::string>().empty());
    EXPECT_EQ(r.json["field"], c.field.empty() ? Json(nullptr) : Json(c.field)) << r.body;
  }
  // The CLI's words: JsonFields' messages, naming the body as "request".
  Reply r = post_json(*client, "/v1/classify", "{\"pairs\": [{\"premise\": \"a\"}]}");
  EXPECT_EQ(r.json["error"], "request: pairs[0]: missing required key \"hypothesis\"");
  EXPECT_EQ(get(*client, "/no/such/path").status, 404);
  // The server is still there and answers good requests.
  EXPECT_EQ(post_json(*client, "/v1/classify", pair_body(2)).status, 200);
}

TEST(ServeLifecycle, ApiKeyQueueFullAndDeadline) {
  const fs::path dir = cohex::testing::make_temp_dir("serve-key");
  write_file_atomic(dir / "key", "s3cret-key\n");
  // The oldest pair waits 600 ms for company, so a queue of 2 pairs stays full meanwhile.
  ServerProcess server(
      "--queue 2 --max-pairs 2 --batch-wait always --max-wait-ms 600 --api-key-file " +
      shell_quote((dir / "key").string()) + " --model " + shell_quote(tiny_model().string()));
  auto client = server.client();
  EXPECT_EQ(post_json(*client, "/v1/classify", pair_body(1)).status, 401);
  EXPECT_EQ(post_json(*client, "/v1/classify", pair_body(1), {{"X-API-Key", "s3cret-kex"}}).status,
            401);
  EXPECT_EQ(get(*client, "/v1/model").status, 401);
  EXPECT_EQ(get(*client, "/healthz").status, 200);  // probes need no key
  const httplib::Headers key = {{"Authorization", "Bearer s3cret-key"}};
  EXPECT_EQ(get(*client, "/v1/model", key).status, 200);
  auto first = std::async(std::launch::async, [&] {
    auto c = server.client();
    return post_json(*c, "/v1/classify", pair_body(2), key);
  });
  // Until the first request's pairs are queued.
  for (int i = 0; i < 200; ++i) {
    if (metric_value(get(*client, "/metrics").body, "cohex_queue_depth") == 2) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Reply full = post_json(*client, "/v1/classify", pair_body(1), {{"X-API-Key", "s3cret-key"}});
  EXPECT_EQ(full.status, 503) << full.body;
  EXPECT_EQ(full.retry_after, "1");
  EXPECT_EQ(first.get().status, 200);

  ServerProcess slow("--deadline-ms 50 --batch-wait always --max-wait-ms 2000 --model " +
                     shell_quote(tiny_model().string()));
  auto slow_client = slow.client();
  Reply late = post_json(*slow_client, "/v1/classify", pair_body(1));
  EXPECT_EQ(late.status, 504) << late.body;
  EXPECT_NE(late.body.find("--deadline-ms"), std::string::npos);
}

TEST(ServeLifecycle, SigtermAnswersEveryAcceptedRequestAndExitsZero) {
  ServerProcess server("--batch-wait always --max-wait-ms 400 --drain-s 20 --model " +
                       shell_quote(tiny_model().string()));
  constexpr int kRequests = 8;
  std::vector<std::future<Reply>> replies;
  for (int i = 0; i < kRequests; ++i) {
    replies.push_back(std::async(std::launch::async, [&server] {
      auto c = server.client();
      return post_json(*c, "/v1/classify", pair_body(1));
    }));
  }
  auto client = server.client();
  for (int i = 0; i < 400; ++i) {
    if (metric_value(get(*client, "/metrics").body, "cohex_queue_depth") == kRequests) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  server.signal(SIGTERM);
  for (auto& r : replies) EXPECT_EQ(r.get().status, 200);
  EXPECT_EQ(server.wait_exit(20), 0) << server.stderr_text();
  EXPECT_NE(server.stderr_text().find("draining"), std::string::npos);
}

TEST(ServeLifecycle, ReloadUnderLoadFailsNothingAndABrokenFolderKeepsServing) {
  const fs::path model = cohex::testing::make_temp_dir("serve-reload") / "model";
  fs::copy(tiny_model(), model);
  ServerProcess server("--max-wait-ms 1 --model " + shell_quote(model.string()));
  auto client = server.client();
  const std::string fingerprint = get(*client, "/v1/model").json["fingerprint"];
  std::atomic<bool> stop{false};
  std::atomic<int> ok{0}, failed{0};
  std::vector<std::thread> clients;
  for (int t = 0; t < 3; ++t) {
    clients.emplace_back([&] {
      auto c = server.client();
      while (!stop) {
        Reply r = post_json(*c, "/v1/classify", pair_body(2));
        ++(r.status == 200 && r.json["results"].size() == 2 ? ok : failed);
      }
    });
  }
  server.signal(SIGHUP);
  Reply reloaded = post_json(*client, "/v1/admin/reload", "");
  EXPECT_EQ(reloaded.status, 200) << reloaded.body;
  EXPECT_EQ(reloaded.json["fingerprint"], fingerprint);
  server.signal(SIGHUP);
  // The three good reloads done (SIGHUP's run on the server's signal thread), before the folder
  // is broken.
  auto reloads_ok = [&] {
    return metric_value(get(*client, "/metrics").body, "cohex_model_reloads_total{result=\"ok\"}");
  };
  for (int i = 0; i < 250 && reloads_ok() < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(reloads_ok(), 3);
  // A broken folder: the reload says why and the old model keeps answering.
  write_file_atomic(model / "config.json", "{\"model_type\": \"no-such-architecture\"}");
  Reply broken = post_json(*client, "/v1/admin/reload", "");
  EXPECT_EQ(broken.status, 500) << broken.body;
  EXPECT_NE(broken.json["error"].get<std::string>().find("still serving"), std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  for (auto& c : clients) c.join();
  EXPECT_EQ(failed.load(), 0);
  EXPECT_GT(ok.load(), 0);
  EXPECT_EQ(get(*client, "/v1/model").json["fingerprint"], fingerprint);
  const std::string metrics = get(*client, "/metrics").body;
  EXPECT_EQ(metric_value(metrics, "cohex_model_reloads_total{result=\"failed\"}"), 1) << metrics;
  EXPECT_NE(server.stderr_text().find("still serving"), std::string::npos);
}

}  // namespace
}  // namespace cohex::serve
