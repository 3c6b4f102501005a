#!/usr/bin/python3
"""Notebook-style walk through cohex from Python: the paper split, a model, its predictions,
Tables I–IV, and a per-class F1 chart (when matplotlib is installed).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/reproduce_table_iv.py

By default the model is the tiny DeBERTa-v3 test fixture (random weights: the pipeline, not the
paper's numbers); --model names any folder `cohex predict` loads (the authors' checkpoints, a
model trained by `cohex train` or the quickstart).
"""

import argparse
import json
import os
from pathlib import Path

import cohex

HERE = Path(__file__).resolve().parents[2]

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--model", default=str(HERE.parent / "shared/fixtures/hf-tiny/deberta-v3-tiny"))
parser.add_argument("--data", default="coexp:", help="the authors' data folder (coexp: finds it)")
parser.add_argument("--out", default="experiments/python-example")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# 1. The paper's split of the authors' two datasets (make_splits.py's, row for row).
parts = cohex.data.split(args.data + "RoboFail_generated.json",
                         args.data + "CounterFactual_generated.json", seed=0)
print({name: len(rows) for name, rows in parts.items()})

# 2. A model folder, loaded once; 3. its probabilities as a NumPy array (n pairs x 3).
model = cohex.Model(args.model)
predictions = model.predict(parts["test"], batch_size=32, max_length=256)
print(model, predictions.probs.shape, predictions.probs.dtype)

# 4. Tables I–IV and the leakage-aware subsets, as `cohex eval` writes them.
report = cohex.eval.report(parts["test"], predictions.labels, train=parts["train"],
                           system_name="example")
(out / "report.json").write_text(json.dumps(report, indent=2) + "\n")
print(cohex.eval.tables_markdown(report, system_name="example"))
print("novel test pairs:", report["subsets"]["novel"]["n"])

# 5. Per-class F1 of each table, where matplotlib is installed.
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no chart")
else:
    tables = ["all", "plan", "observation", "unseen"]
    fig, ax = plt.subplots(figsize=(6, 3))
    for k, c in enumerate("CEN"):
        f1 = [report["subsets"][t]["per_class"][c]["f1"] for t in tables]
        ax.bar([i + 0.25 * k for i in range(len(tables))], f1, width=0.25, label=c)
    ax.set_xticks([i + 0.25 for i in range(len(tables))], ["I", "II", "III", "IV"])
    ax.set_ylabel("F1")
    ax.legend()
    fig.savefig(os.fspath(out / "f1.png"), dpi=100)
    print("wrote", out / "f1.png")
