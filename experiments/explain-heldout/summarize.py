"""The explanations experiment's table: mean ± sd over the model's training seeds of explain
--all's score (summary.json "score"), the model alone and with the rule checker first.
Usage: python3 summarize.py RUNS_DIR"""
import json
import statistics
import sys
from pathlib import Path

SEEDS = [0, 1, 2]
# (folder prefix, mode) -> row name; folders are explain-<prefix><seed>-<mode>.
ROWS = [("", "model", "quickstart model alone"),
        ("", "rules", "rules first, then the quickstart model"),
        ("recipe-", "model", "offline recipe's model alone"),
        ("recipe-", "rules", "rules first, then the offline recipe's model")]


def mean_sd(values):
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.mean(values):.1f} ± {sd:.1f}"


def main():
    runs = Path(sys.argv[1])
    print("| classifier | episodes | critical errors (% of unsupported texts) | false replacements "
          "(% of supported texts) | presented coherent (% of episodes) |")
    print("|---|---:|---:|---:|---:|")
    families = {}
    for prefix, mode, name in ROWS:
        totals = []
        for seed in SEEDS:
            summary = runs / f"explain-{prefix}{seed}-{mode}" / "summary.json"
            score = json.loads(summary.read_text())["score"]
            totals.append(score["total"])
            for family, t in score["families"].items():
                families.setdefault((prefix + mode, family), []).append(t)
        cells = [mean_sd([t[k] for t in totals]) for k in
                 ("critical_error_pct", "false_replacement_pct", "presented_coherent_pct")]
        print(f"| {name} | {totals[0]['episodes']} | " + " | ".join(cells) + " |")
    print()
    print("Per failure family (critical errors % / false replacements % / presented coherent %):")
    print()
    print("| family | " + " | ".join(name for _, _, name in ROWS) + " |")
    print("|---|" + "---|" * len(ROWS))
    for family in sorted({f for _, f in families}):
        cells = []
        for prefix, mode, _ in ROWS:
            ts = families[(prefix + mode, family)]
            cells.append(" / ".join(mean_sd([t[k] for t in ts]) for k in
                                    ("critical_error_pct", "false_replacement_pct",
                                     "presented_coherent_pct")))
        print(f"| {family} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
