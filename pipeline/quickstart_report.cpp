// What `cohex quickstart` prints (and keeps as quickstart.md): Tables I–IV per data set with
// the majority-class baseline beside our row, and a plain statement of what the model is.

#include <fmt/format.h>

#include <cmath>

#include "data/unseen_tasks.h"
#include "eval/paper_numbers.h"
#include "eval/report.h"
#include "pipeline/quickstart.h"

namespace cohex::pipeline {

namespace {

std::string duration(double seconds) {
  const long long s = std::llround(seconds);
  return s >= 60 ? fmt::format("{}m{:02d}s", s / 60, s % 60) : fmt::format("{}s", s);
}

// Display width of a UTF-8 string (one column per code point: the symbols are single-width).
size_t width(const std::string& s) {
  size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

std::string pad(const std::string& s, size_t w) {
  return s + std::string(w > width(s) ? w - width(s) : 0, ' ');
}

struct Row {
  std::string name;
  std::array<double, kNumCoherence> f1;
  double macro;
};

Row row_of(const std::string& name, const eval::Metrics& m) {
  return {name, {m.per_class[0].f1, m.per_class[1].f1, m.per_class[2].f1}, m.macro_f1};
}

// A Markdown table padded so that it also reads as plain text on a terminal.
std::string table(const std::vector<Row>& rows) {
  size_t w = width("System");
  for (const Row& r : rows) w = std::max(w, width(r.name));
  std::string out = "| " + pad("System", w) + " | ⊥ (C) F1 | ⊨ (E) F1 | ⊭ (N) F1 | macro-F1 |\n";
  out += "| " + std::string(w, '-') + " | -------: | -------: | -------: | -------: |\n";
  for (const Row& r : rows) {
    out += fmt::format("| {} | {:>8.2f} | {:>8.2f} | {:>8.2f} | {:>8.2f} |\n", pad(r.name, w),
                       r.f1[0], r.f1[1], r.f1[2], r.macro);
  }
  return out;
}

std::string track_text(const QuickstartTrack& t, bool with_paper_rows) {
  std::string s = "## " + t.title + "\n\n";
  s += fmt::format(
      "{} train / {} val / {} test pairs; vocabulary {} pieces; {} parameters; {} epoch{} at "
      "learning rate {:g} ({} steps); best validation macro-F1 {:.2f}; {}.\n\n",
      t.train_pairs, t.val_pairs, t.test_pairs, t.vocab_pieces, t.parameters, t.epochs,
      t.epochs == 1 ? "" : "s", t.learning_rate, t.steps, t.best_val_macro_f1, duration(t.seconds));
  if (!with_paper_rows) {
    s += eval::markdown_sentence(eval::paper_rows_absent_line(
        t.name == "generated" ? "generated data" : t.name, t.test_pairs));
  }
  const std::string baseline_name = fmt::format(
      "majority class (always {} {})", coherence_symbol(t.majority), to_string(t.majority));
  for (const eval::PaperTable& pt : eval::paper_tables()) {
    const eval::Metrics& m = t.eval.subset(pt.subset);
    s += fmt::format(
        "{}: {} (n = {})\n\n", pt.table,
        pt.subset == "unseen" ? data::unseen_caption(t.unseen_task_types) : pt.description, m.n);
    if (m.n == 0) {
      s += "No pairs of this subset in the test split.\n\n";
      continue;
    }
    std::vector<Row> rows = {row_of("this run (from scratch)", m),
                             row_of(baseline_name, t.baseline.subset(pt.subset))};
    if (with_paper_rows) {
      for (const eval::PaperRow& r : pt.rows) {
        rows.push_back({r.system + " (paper, pre-trained)", r.f1, r.macro_f1});
      }
    }
    s += table(rows) + "\n";
  }
  return s;
}

}  // namespace

std::string format_quickstart(const QuickstartResult& result, const std::string& out_dir) {
  std::string s = "# cohex quickstart\n\n";
  long long params = result.tracks.empty() ? 0 : result.tracks.front().parameters;
  s += fmt::format(
      "A small DeBERTa-v3-architecture model ({} parameters) trained from scratch: random "
      "initialisation, no pre-trained weights, no download. It shows the whole toolkit working "
      "(generation, split, vocabulary, training, evaluation); it is not the paper's model.\n\n",
      params);
  for (const QuickstartTrack& t : result.tracks) {
    s += track_text(t, /*with_paper_rows=*/t.name == "paper-split");
  }
  if (!result.paper_split_note.empty()) {
    s += "The paper's split was not run: " + result.paper_split_note + ".\n\n";
  }
  for (const QuickstartTrack& t : result.tracks) {
    s += fmt::format("{}: macro-F1 {:.2f} on all test pairs; majority-class baseline {:.2f}.\n",
                     t.name == "generated" ? "Generated data" : "Paper split", t.eval.macro_f1(),
                     t.baseline.macro_f1());
  }
  s += "\nThe model above was trained from scratch on data cohex generated itself";
  s += result.tracks.size() > 1 ? " (and, separately, on the paper's split)" : "";
  s += "; the paper fine-tunes the NLI-pretrained DeBERTa-v3-base instead. To run the paper's "
       "configuration, download the four checkpoints listed in docs/reproducing.md (\"With "
       "downloaded checkpoints\") into models/ and run:\n\n"
       "    build/cohex experiment configs/paper/all.json --models-dir models\n\n";
  s += fmt::format(
      "Everything is in {}/ (quickstart.md, generated/eval/report.md, SVG charts, "
      "checkpoints). Finished in {}.\n",
      out_dir, duration(result.seconds));
  return s;
}

}  // namespace cohex::pipeline
