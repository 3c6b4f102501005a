#!/usr/bin/env python3
"""validation.md of one offline ablation: each run's best validation macro-F1.

Nothing is chosen inside an ablation (every setting is the offline recipe's, chosen on the
validation split in experiments/offline/), but the science rules ask for every configuration's
validation score to be logged: this reads the step and validation macro-F1 of each run's kept
checkpoint (train/metrics.json, "best") for every row of results.json.

    python3 experiments/validation_scores.py data-size   # writes experiments/ablation-data-size-offline/validation.md
"""
import datetime
import json
import os
import statistics
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: validation_scores.py NAME (e.g. data-size)")
    name = sys.argv[1]
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    folder = os.path.join(root, "experiments", f"ablation-{name}-offline")
    results = json.load(open(os.path.join(folder, "results.json")))
    rows, means = [], []
    for system in results["systems"]:
        scores = []
        for seed, run in zip(system["seeds"], system["runs"]):
            metrics = json.load(open(os.path.join(root, run, "train", "metrics.json")))
            best = metrics["best"]
            scores.append(best["val"]["macro_f1"])
            rows.append(f"| {system['name']} | {seed} | {best['step']} | {scores[-1]:.4f} |")
        sd = statistics.stdev(scores) if len(scores) > 1 else 0.0
        means.append(f"- {system['name']}: {statistics.mean(scores):.3f} ± {sd:.3f} "
                     "(mean ± sd over the seeds)")
    today = datetime.date.today().isoformat()
    text = "\n".join([
        f"# Validation scores of the runs ({name}, offline)", "",
        "Nothing was chosen in this ablation: every setting is the offline recipe's (chosen on "
        "the validation split in selection rounds 2–5, `experiments/offline/results.md`), and "
        "each run keeps its best checkpoint by validation macro-F1 (`select_best`). These are "
        "those best validation scores, read from each run's `train/metrics.json` by "
        f"`experiments/validation_scores.py {name}`, {today}.", "",
        "| System | seed | best step | validation macro-F1 |", "|---|---|---|---|", *rows, "",
        *means, ""])
    out = os.path.join(folder, "validation.md")
    with open(out + ".tmp", "w") as f:
        f.write(text)
    os.replace(out + ".tmp", out)
    print(out)


if __name__ == "__main__":
    main()
