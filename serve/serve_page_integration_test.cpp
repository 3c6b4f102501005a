// GET / of `cohex serve` in headless Chromium: the page served, its own script unchanged, submits
// a premise and an explanation to the running server (POST /v1/classify) and renders the verdict
// with the probabilities the API gives for the same pair; and explains an episode (POST
// /v1/explain) with its SVG graphic. Chromium loads a copy of the served page with a <base> at
// the server (so that the page's relative fetches reach it) and a few lines that fill the form
// and submit it, as a person would; --dump-dom prints the DOM once the fetches are done.

#include <gtest/gtest.h>

#include <cstdlib>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "serve/test_fixtures_server.h"
#include "tests/command.h"

namespace cohex::serve {
namespace {

namespace fs = std::filesystem;
using cohex::testing::shell_quote;
using testing::get;
using testing::post_json;
using testing::ServerProcess;
using testing::tiny_model;

// The served page with <base href> at the server and `script` run after the page's own.
fs::path page_copy(const ServerProcess& server, const fs::path& dir, const std::string& script) {
  auto client = server.client();
  auto r = get(*client, "/");
  EXPECT_EQ(r.status, 200);
  std::string html = r.body;
  const std::string base =
      "<head>\n<base href=\"http://127.0.0.1:" + std::to_string(server.port()) + "/\">";
  html.replace(html.find("<head>"), 6, base);
  html.replace(html.rfind("</body>"), 7, "<script>\n" + script + "\n</script>\n</body>");
  const fs::path page = dir / "page.html";
  write_file_atomic(page, html);
  return page;
}

// The DOM after the page's scripts and fetches (headless Chromium; the file:// page may fetch
// from the loopback server only with web security off).
std::string dump_dom(const fs::path& dir, const fs::path& page) {
  auto r = cohex::testing::run_command(
      "cd " + shell_quote(dir.string()) + " && HOME=" + shell_quote(dir.string()) +
      " timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-web-security "
      "--user-data-dir=" +
      shell_quote((dir / "profile").string()) + " --virtual-time-budget=20000 --dump-dom " +
      shell_quote("file://" + page.string()) + " 2>/dev/null");
  EXPECT_EQ(r.exit_code, 0) << r.output.substr(0, 2000);
  return r.output;
}

TEST(ServePage, ClassifiesAPairInHeadlessChromium) {
  ASSERT_EQ(std::system("command -v chromium >/dev/null 2>&1"), 0)
      << "chromium is not installed (scripts/bootstrap.sh installs Debian's chromium)";
  ServerProcess server("--model " + shell_quote(tiny_model().string()));
  const std::string premise = "The robot moved to the pot. The robot picked up the pot.";
  const std::string hypothesis = "The robot failed to pick up the pot because an egg was on it.";
  // What the API says of the pair.
  auto client = server.client();
  auto api =
      post_json(*client, "/v1/classify",
                Json{{"pairs", {{{"premise", premise}, {"hypothesis", hypothesis}}}}}.dump());
  ASSERT_EQ(api.status, 200) << api.body;
  const Json& want = api.json["results"][0];

  const fs::path dir = cohex::testing::make_temp_dir("serve-page");
  const std::string fill =
      "document.getElementById('premise').value = " + Json(premise).dump() +
      ";\ndocument.getElementById('hypothesis').value = " + Json(hypothesis).dump() +
      ";\ndocument.getElementById('classify-form').requestSubmit();";
  const std::string dom = dump_dom(dir, page_copy(server, dir, fill));
  const std::string label = want["label"].get<std::string>();
  EXPECT_NE(dom.find("id=\"verdict\""), std::string::npos) << dom.substr(0, 4000);
  EXPECT_NE(dom.find("data-label=\"" + label + "\">" + label + " — "), std::string::npos)
      << dom.substr(0, 4000);
  // Each probability, as the page prints it (4 decimals).
  for (const auto& [key, p] : want["probs"].items()) {
    char text[32];
    std::snprintf(text, sizeof text, "%.4f", p.get<double>());
    EXPECT_NE(dom.find("<td>" + key + "</td><td class=\"n\">" + text), std::string::npos)
        << key << " " << text << "\n"
        << dom.substr(0, 4000);
  }
  EXPECT_EQ(dom.find("classify-result-error"), std::string::npos) << dom.substr(0, 4000);
}

TEST(ServePage, ExplainsAnEpisodeWithItsGraphic) {
  ASSERT_EQ(std::system("command -v chromium >/dev/null 2>&1"), 0)
      << "chromium is not installed (scripts/bootstrap.sh installs Debian's chromium)";
  ServerProcess server("--model " + shell_quote(tiny_model().string()));
  const std::string episode =
      read_file(cohex::testing::source_dir() / "fuzz" / "corpus" / "episode" / "blocked.json");
  auto client = server.client();
  auto api = post_json(*client, "/v1/explain", episode);
  ASSERT_EQ(api.status, 200) << api.body;
  const fs::path dir = cohex::testing::make_temp_dir("serve-page");
  const std::string fill = "document.getElementById('episode').value = " + Json(episode).dump() +
                           ";\ndocument.getElementById('explain-form').requestSubmit();";
  const std::string dom = dump_dom(dir, page_copy(server, dir, fill));
  const Json& doc = api.json;
  const std::string text = doc["refined"].is_object() ? doc["refined"]["text"].get<std::string>()
                                                      : doc["base"]["text"].get<std::string>();
  EXPECT_NE(dom.find("id=\"explanation\""), std::string::npos) << dom.substr(0, 4000);
  EXPECT_NE(dom.find(">" + text + "</p>"), std::string::npos) << text << "\n"
                                                              << dom.substr(0, 4000);
  // The graphic: the server's SVG inside the figure's div.
  const auto figure = dom.find("<div id=\"explain-figure\">");
  ASSERT_NE(figure, std::string::npos) << dom.substr(0, 4000);
  const auto svg = dom.find("<svg", figure);
  EXPECT_NE(svg, std::string::npos) << dom.substr(figure, 2000);
  EXPECT_LT(svg, dom.find("</svg>", figure)) << dom.substr(figure, 2000);
  EXPECT_EQ(dom.find("explain-result-error"), std::string::npos) << dom.substr(0, 4000);
}

}  // namespace
}  // namespace cohex::serve
