// `cohex report DIR... --out report.html`: one self-contained HTML page over experiment,
// quickstart or training output folders (see pipeline/html_report.h).

#include <memory>

#include "cli/commands.h"
#include "pipeline/html_report.h"

namespace cohex::cli {

void add_report_command(CLI::App& app) {
  auto opts = std::make_shared<pipeline::HtmlReportOptions>();
  auto* sub = app.add_subcommand(
      "report",
      "Write one self-contained HTML page (inline SVG and CSS, works offline) from experiment, "
      "quickstart or training output folders: Tables I-IV (beside the paper's rows on the paper's "
      "test split), learning curves, F1 charts, confusion matrices, an error browser over every "
      "test pair and each run's configuration; for a `cohex train` or `cohex pretrain` folder, "
      "its logged scalars smoothed as TensorBoard does");
  sub->add_option("dirs", opts->dirs,
                  "experiment output folders (holding results.json), quickstart folders (holding "
                  "quickstart.json) or training folders (holding train_log.jsonl), in page order")
      ->required();
  sub->add_option("--out", opts->out, "the HTML file to write, e.g. report.html")->required();
  sub->add_option("--svg-dir", opts->svg_dir,
                  "also write every chart as a standalone SVG file into this folder");
  sub->add_option("--csv", opts->csv_dir,
                  "also write the numbers as CSV files (tables, summary with CIs, curves, every "
                  "prediction) into this folder");
  sub->add_option("--page-size", opts->page_size,
                  "error-browser rows the page shows at once with scripts on (default 20000)")
      ->check(positive_number());
  add_force_flag(sub, &opts->force, "--svg-dir / --csv");
  sub->callback([opts] {
    opts->command = "cohex report";
    for (const std::string& d : opts->dirs) opts->command += " " + d;
    opts->command += " --out " + opts->out;
    pipeline::write_html_report(*opts);
  });
}

}  // namespace cohex::cli
