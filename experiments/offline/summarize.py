#!/usr/bin/python3
"""The offline recipe: the selection-round table (validation) and the test table of experiments/offline/runs,
mean ± sd over seeds. Usage: /usr/bin/python3 experiments/offline/summarize.py [RUNS]"""
import json
import pathlib
import statistics
import sys

runs = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "experiments/offline/runs")
# (row, its seeds' run folders under RUNS): round 1's five rows, then round 2's larger encoder.
rows = [(r, f"ft-{r}-s*") for r in ["scratch", "mlm", "rtd", "coh-scratch", "coh-mlm"]]
rows.append(("coh-scratch-h128", "r2-h128/ft-coh-scratch-s*"))
rows.append(("coh-scratch-h128-ft20", "r2-h128/ft20-coh-scratch-s*"))  # round 3
rows.append(("coh-scratch-h128-ft30", "r2-h128/ft30-coh-scratch-s*"))  # round 4
# Round 5: round 4's models with the rule checker first (cohex eval --rules-first); its val and
# test reports sit in val-hybrid/ and test-hybrid/ of round 4's run folders.
HYBRID = "coh-scratch-h128-ft30-rules"
rows.append((HYBRID, "r2-h128/ft30-coh-scratch-s*"))
# Round 6: the same with the rule checker's free-text reader (--rules-free-text), in
# val-hybrid-free-text/ and test-hybrid-free-text/.
FREE = "coh-scratch-h128-ft30-rules-free-text"
rows.append((FREE, "r2-h128/ft30-coh-scratch-s*"))
REPORTS = {HYBRID: "hybrid", FREE: "hybrid-free-text"}
# Round 10's ablation rows (run_ablation_finetune_start.sh): the recipe's fine-tuning from random weights and
# from MLM pre-training only (no coherence stage), alone and with the rule checker first.
# Round 13's: RTD pre-training only, and MLM pre-training then the coherence stage (round 11's
# fine-tuned runs).
for start in ("scratch", "mlm", "rtd", "coh-mlm"):
    name = f"{start}-h128-ft30"
    runs_glob = "r11-coh-mlm-h128/ft30-s*" if start == "coh-mlm" else f"r10-{name}-s*"
    rows += [(name, runs_glob), (name + "-rules", runs_glob), (name + "-rules-free-text", runs_glob)]
    REPORTS[name + "-rules"] = "hybrid"
    REPORTS[name + "-rules-free-text"] = "hybrid-free-text"
subsets = [("all", "Table I"), ("unseen", "Table IV"), ("novel", "novel"),
           ("source:counterfactual", "CF pairs"), ("source:robofail", "RoboFail pairs")]


def ms(values):
    if not values:
        return "—"
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.mean(values):.3f} ± {sd:.3f}"


print("| row | val macro-F1 | " + " | ".join(name for _, name in subsets) + " |")
print("|---|---|" + "---|" * len(subsets))
for row, pattern in rows:
    seeds = sorted(runs.glob(pattern))
    if row in REPORTS:
        val_dir = "val-" + REPORTS[row]
        seeds = [s for s in seeds if (s / val_dir / "report.json").exists()]
        val = [json.load(open(s / val_dir / "report.json"))["subsets"]["all"]["macro_f1"]
               for s in seeds]
    else:
        val = [json.load(open(s / "metrics.json"))["best"]["val"]["macro_f1"] for s in seeds]
    cells = []
    for key, _ in subsets:
        vals = []
        for s in seeds:
            report = s / ("test-" + REPORTS[row] if row in REPORTS else "test") / "report.json"
            if report.exists():
                vals.append(json.load(open(report))["subsets"][key]["macro_f1"])
        cells.append(ms(vals))
    print(f"| {row} | {ms(val)} | " + " | ".join(cells) + " |")
