// scripts/serve_load.sh --quick with the tiny DeBERTa-v3 fixture: malformed bodies mixed into
// load (every good request answered with its reference probabilities, every bad one 400, the
// same process, RSS flat), SIGTERM and SIGHUP under load, and two replicas behind nginx with one
// killed mid-run. Each property is asserted here from the script's per-stage numbers. Skipped,
// saying why, only where Debian's wrk or nginx is not installed (scripts/bootstrap.sh installs
// both).

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "serve/test_fixtures_server.h"
#include "tests/command.h"

namespace cohex::serve {
namespace {

namespace fs = std::filesystem;
using cohex::testing::shell_quote;

long socket_errors(const Json& r) {
  return r.at("connect_errors").get<long>() + r.at("read_errors").get<long>() +
         r.at("write_errors").get<long>() + r.at("timeouts").get<long>();
}

TEST(ServeLoad, QuickFaultsOnLoopback) {
  for (const char* tool : {"wrk", "nginx"}) {
    const std::string probe =
        std::string("command -v ") + tool + " >/dev/null 2>&1 || test -x " + "/usr/sbin/" + tool;
    if (std::system(probe.c_str()) != 0) {
      GTEST_SKIP() << tool << " is not installed (Debian: apt-get install wrk nginx-light)";
    }
  }
  const fs::path out = cohex::testing::make_temp_dir("serve-load");
  const fs::path script = cohex::testing::source_dir() / "scripts" / "serve_load.sh";
  auto r = cohex::testing::run_command(
      "COHEX=" + shell_quote(COHEX_BINARY) + " " + shell_quote(script.string()) +
      " --quick --count 400 --model " + shell_quote(testing::tiny_model().string()) + " --out " +
      shell_quote(out.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::map<std::string, Json> stage;
  for_each_json_line(read_file(out / "results.jsonl"), "results.jsonl",
                     [&](const Json& j, const std::string&) { stage[j.at("stage")] = j; });
  ASSERT_EQ(stage.size(), 4u) << r.output;

  // 400 requests (two threads of 200 answers), every 20th malformed.
  const Json& mixed = stage.at("mixed");
  EXPECT_EQ(mixed["answered"].get<long>(), 400);
  EXPECT_EQ(mixed["wrong"].get<long>(), 0);
  EXPECT_EQ(mixed["other"].get<long>(), 0);
  EXPECT_EQ(mixed["ok"].get<long>() + mixed["bad_400"].get<long>(), 400);
  EXPECT_GE(mixed["bad_400"].get<long>(), 16);  // 5% of 400, less those still in flight
  EXPECT_LE(mixed["bad_400"].get<long>(), mixed["sent_bad"].get<long>());
  EXPECT_EQ(socket_errors(mixed), 0);
  EXPECT_EQ(mixed["alive"].get<int>(), 1);
  // The server's own counts: it answered at least what wrk saw, and no bad body got a 200.
  EXPECT_GE(mixed["server_200"].get<long>(), mixed["ok"].get<long>());
  EXPECT_LE(mixed["server_200"].get<long>(), mixed["sent_good"].get<long>());
  EXPECT_GE(mixed["server_400"].get<long>(), mixed["bad_400"].get<long>());
  EXPECT_LE(mixed["server_400"].get<long>(), mixed["sent_bad"].get<long>());
  const double rss0 = mixed["rss_start_kb"].get<double>();
  EXPECT_GE(mixed["rss_min_kb"].get<double>(), 0.9 * rss0);
  EXPECT_LE(mixed["rss_max_kb"].get<double>(), 1.1 * rss0);

  const Json& term = stage.at("sigterm");
  EXPECT_EQ(term["exit_status"].get<int>(), 0);
  EXPECT_GT(term["ok"].get<long>(), 0);
  EXPECT_EQ(term["wrong"].get<long>(), 0);
  EXPECT_EQ(term["other"].get<long>(), 0);
  EXPECT_EQ(term["timeouts"].get<long>(), 0);

  const Json& hup = stage.at("sighup");
  EXPECT_EQ(hup["reloads"].get<int>(), 2);
  EXPECT_GT(hup["ok"].get<long>(), 0);
  EXPECT_EQ(hup["ok"].get<long>(), hup["answered"].get<long>());
  EXPECT_EQ(socket_errors(hup), 0);

  // Killed after answering requests of the load; nginx saw it fail and sent them elsewhere.
  const Json& lb = stage.at("nginx");
  EXPECT_GE(lb["killed_after"].get<long>(), 20);
  EXPECT_GT(lb["nginx_upstream_errors"].get<long>(), 0);
  EXPECT_GT(lb["ok"].get<long>(), 0);
  EXPECT_EQ(lb["ok"].get<long>(), lb["answered"].get<long>());
  EXPECT_EQ(socket_errors(lb), 0);
  for (const auto& [name, j] : stage) EXPECT_TRUE(j["pass"].get<bool>()) << name;
}

}  // namespace
}  // namespace cohex::serve
