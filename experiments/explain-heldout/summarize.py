"""The explanations experiment's table: mean ± sd over the model's training seeds of explain
--all's score (summary.json "score"), the model alone and with the rule checker first.
Usage: python3 summarize.py RUNS_DIR"""
import json
import statistics
import sys
from pathlib import Path

SEEDS = [0, 1, 2]
MODES = [("model", "model alone"), ("rules", "rules first, then the model")]


def mean_sd(values):
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.mean(values):.1f} ± {sd:.1f}"


def main():
    runs = Path(sys.argv[1])
    print("| classifier | episodes | critical errors (% of unsupported texts) | false replacements "
          "(% of supported texts) | presented coherent (% of episodes) |")
    print("|---|---:|---:|---:|---:|")
    families = {}
    for mode, name in MODES:
        totals = []
        for seed in SEEDS:
            score = json.loads((runs / f"explain-{seed}-{mode}" / "summary.json").read_text())["score"]
            totals.append(score["total"])
            for family, t in score["families"].items():
                families.setdefault((mode, family), []).append(t)
        cells = [mean_sd([t[k] for t in totals]) for k in
                 ("critical_error_pct", "false_replacement_pct", "presented_coherent_pct")]
        print(f"| {name} | {totals[0]['episodes']} | " + " | ".join(cells) + " |")
    print()
    print("Per failure family (critical errors % / false replacements % / presented coherent %):")
    print()
    print("| family | model alone | rules first |")
    print("|---|---|---|")
    for family in sorted({f for _, f in families}):
        cells = []
        for mode, _ in MODES:
            ts = families[(mode, family)]
            cells.append(" / ".join(mean_sd([t[k] for t in ts]) for k in
                                    ("critical_error_pct", "false_replacement_pct",
                                     "presented_coherent_pct")))
        print(f"| {family} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
