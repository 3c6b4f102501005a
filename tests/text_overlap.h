#pragma once
// Whether any two pieces of text on a page overlap, as headless Chromium lays the page out at a
// given width: a test helper for every HTML page cohex writes (explanation.html, explain's
// summary.html, report.html). The page is copied with tests/text_overlap.js injected before
// </body> and a <base> pointing at its own folder (so that relative images and styles still
// load), opened with `chromium --headless --dump-dom`, and the script's findings read back from
// the dumped DOM. Options add a chart legend's colour squares as text and SVG text past its
// chart's edge (report.html's charts). See text_overlap.js for what counts as a piece of text and
// as an overlap.

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex::testing {

/// One piece of text and its box (CSS px, the viewport's top-left origin).
struct TextBox {
  std::string text;  // its first 80 characters
  double left = 0, top = 0, right = 0, bottom = 0;
};

/// Two pieces of text that overlap.
struct TextOverlap {
  TextBox a, b;
};

/// What one measurement found.
struct TextOverlapReport {
  int width = 0;  // the viewport width the page was laid out at
  int texts = 0;  // pieces of text measured (a page that measured nothing proves nothing)
  std::vector<TextOverlap> overlaps;
  std::vector<TextBox> cut;  // SVG text past its own <svg> (TextOverlapOptions::chart_edges)
};

/// What else a measurement looks for (both off: text against text only).
struct TextOverlapOptions {
  bool swatches = false;     // a chart legend's colour squares (≤ 16 px) count as text
  bool chart_edges = false;  // SVG text running past its own <svg> is listed in `cut`
};

/// Whether `chromium` is on PATH.
inline bool chromium_available() { return std::system("command -v chromium >/dev/null 2>&1") == 0; }

namespace text_overlap_detail {

inline std::string unescape_html(std::string s) {
  const std::pair<const char*, const char*> kEntities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&nbsp;", "\u00a0"}, {"&amp;", "&"}};
  for (const auto& [from, to] : kEntities) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + 1)) {
      s.replace(at, std::char_traits<char>::length(from), to);
    }
  }
  return s;
}

inline TextBox text_box(const Json& text, const Json& box) {
  return {text.get<std::string>(), box.at(0).get<double>(), box.at(1).get<double>(),
          box.at(2).get<double>(), box.at(3).get<double>()};
}

// The page with the script, its options and a <base> for its own folder.
inline std::string instrumented(const std::filesystem::path& page,
                                const TextOverlapOptions& options) {
  std::string html = read_file(page);
  const std::string base =
      "<base href=\"file://" + std::filesystem::absolute(page).parent_path().string() + "/\">";
  const size_t head = html.find("<head>");
  if (head != std::string::npos) {
    html.insert(head + 6, base);
  } else {
    html = base + html;
  }
  const std::string script =
      "<script>\nwindow.cohexTextOverlapOptions = " +
      Json{{"swatches", options.swatches}, {"chart_edges", options.chart_edges}}.dump() + ";\n" +
      read_file(source_dir() / "tests" / "text_overlap.js") + "</script>\n";
  const size_t body = html.rfind("</body>");
  if (body != std::string::npos) {
    html.insert(body, script);
  } else {
    html += script;
  }
  return html;
}

}  // namespace text_overlap_detail

/// Lays `html_path` out at `width` px (the window 2000 px high; the page may be longer) and
/// returns every pair of overlapping pieces of text, and what else `options` asks for. Throws
/// std::runtime_error, with Chromium's log, when Chromium fails or the script's result is
/// missing from the dumped DOM.
inline TextOverlapReport text_overlap_report(const std::filesystem::path& html_path,
                                             int width,
                                             const TextOverlapOptions& options = {}) {
  namespace fs = std::filesystem;
  const fs::path dir = make_temp_dir("text-overlap");
  const fs::path page = dir / "page.html", dom = dir / "dom.html", log = dir / "chromium.log";
  write_file_atomic(page, text_overlap_detail::instrumented(html_path, options));
  const std::string cmd =
      "cd " + shell_quote(dir.string()) + " && HOME=" + shell_quote(dir.string()) +
      " timeout 120 chromium --headless --no-sandbox --disable-gpu --hide-scrollbars "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--no-first-run --user-data-dir=" +
      shell_quote((dir / "profile").string()) + " --window-size=" + std::to_string(width) +
      ",2000 --virtual-time-budget=5000 --dump-dom " +
      shell_quote("file://" + fs::absolute(page).string()) + " >" + shell_quote(dom.string()) +
      " 2>" + shell_quote(log.string());
  if (std::system(cmd.c_str()) != 0) {
    throw std::runtime_error("chromium failed on " + html_path.string() + ": " + read_file(log));
  }
  const std::string out = read_file(dom);
  const std::string open = "<pre id=\"cohex-text-overlaps\">";
  const size_t at = out.rfind(open);  // the last: the script's own comment names the tag
  if (at == std::string::npos) {
    throw std::runtime_error("the overlap script did not run on " + html_path.string() + ": " +
                             read_file(log));
  }
  const size_t from = at + open.size();
  const Json doc = Json::parse(
      text_overlap_detail::unescape_html(out.substr(from, out.find("</pre>", from) - from)));
  TextOverlapReport report;
  report.width = doc.at("width").get<int>();
  report.texts = doc.at("texts").get<int>();
  for (const auto& o : doc.at("overlaps")) {
    report.overlaps.push_back({text_overlap_detail::text_box(o.at("a"), o.at("a_box")),
                               text_overlap_detail::text_box(o.at("b"), o.at("b_box"))});
  }
  for (const auto& c : doc.at("cut")) {
    report.cut.push_back(text_overlap_detail::text_box(c.at("text"), c.at("box")));
  }
  return report;
}

/// Whether `overlaps` holds a pair of the text `a` with the text `b`, in either order.
inline bool has_overlap(const std::vector<TextOverlap>& overlaps,
                        const std::string& a,
                        const std::string& b) {
  for (const auto& o : overlaps) {
    if ((o.a.text == a && o.b.text == b) || (o.a.text == b && o.b.text == a)) return true;
  }
  return false;
}

/// The overlapping pairs of text_overlap_report.
inline std::vector<TextOverlap> text_overlaps(const std::filesystem::path& html_path, int width) {
  return text_overlap_report(html_path, width).overlaps;
}

namespace text_overlap_detail {

inline std::string box_text(const TextBox& b) {
  return "\"" + b.text + "\" [" + std::to_string(b.left) + ", " + std::to_string(b.top) + ", " +
         std::to_string(b.right) + ", " + std::to_string(b.bottom) + "]";
}

}  // namespace text_overlap_detail

/// The pairs one per line, for a failure message.
inline std::string describe(const std::vector<TextOverlap>& overlaps) {
  std::string s;
  for (const auto& o : overlaps) {
    s += text_overlap_detail::box_text(o.a) + " overlaps " + text_overlap_detail::box_text(o.b) +
         "\n";
  }
  return s;
}

/// The texts past their chart's edge one per line, for a failure message.
inline std::string describe(const std::vector<TextBox>& cut) {
  std::string s;
  for (const auto& c : cut) s += text_overlap_detail::box_text(c) + " runs past its chart\n";
  return s;
}

}  // namespace cohex::testing
