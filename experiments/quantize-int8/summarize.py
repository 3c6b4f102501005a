#!/usr/bin/python3
"""`--quantize int8` against float32 on Tables I-IV: the markdown of results.md from run.sh's
RUNS folder (NAME-none/ and NAME-int8/ eval outputs per model).
Usage: /usr/bin/python3 experiments/quantize-int8/summarize.py [RUNS]"""
import json
import pathlib
import statistics
import sys

runs = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "experiments/quantize-int8/runs")
TABLES = [("all", "I"), ("plan", "II"), ("observation", "III"), ("unseen", "IV")]


def subsets(folder):
    return json.loads((folder / "report.json").read_text())["subsets"]


def labels(folder):
    lines = (folder / "predictions.jsonl").read_text().splitlines()
    return [json.loads(line) for line in lines if line.strip()]


def model_rows(name):
    """Per table: (macro-F1 float32, macro-F1 int8); and the prediction agreement."""
    fp32, int8 = runs / f"{name}-none", runs / f"{name}-int8"
    a, b = subsets(fp32), subsets(int8)
    tables = {t: (a[t]["macro_f1"], b[t]["macro_f1"]) for t, _ in TABLES}
    classes = {c: (a["all"]["per_class"][c]["f1"], b["all"]["per_class"][c]["f1"]) for c in "CEN"}
    pa, pb = labels(fp32), labels(int8)
    assert len(pa) == len(pb)
    changed = sum(x["label"] != y["label"] for x, y in zip(pa, pb))
    diffs = [abs(x["probs"][c] - y["probs"][c]) for x, y in zip(pa, pb) for c in "CEN"]
    dprob = (statistics.mean(diffs), max(diffs))
    # Pairs float32 decides by less than 0.05 of probability: those int8 could flip.
    close = sum(1 for x in pa if (lambda p: p[-1] - p[-2])(sorted(x["probs"].values())) < 0.05)
    recorded = fp32 / "recorded-report.json"
    reproduced = None
    if recorded.exists():
        rec = json.loads(recorded.read_text())["subsets"]
        reproduced = max(abs(rec[t]["macro_f1"] - a[t]["macro_f1"]) for t, _ in TABLES)
    return tables, classes, changed, len(pa), dprob, close, reproduced


names = sorted({p.name.rsplit("-", 1)[0] for p in runs.glob("*-none")
                if (runs / (p.name[:-5] + "-int8") / "report.json").exists()})
out = ["# `--quantize int8` against float32: Tables I-IV on the paper's test split", "",
       "Written by `experiments/quantize-int8/run.sh` (summarize.py); macro-F1 of each table, "
       "float32 / int8 / int8 - float32; labels changed: test pairs whose predicted label differs; "
       "fp32 margin < 0.05: pairs whose two most probable classes are that close in float32; "
       "Δprob: |int8 - float32| over every pair's three probabilities; fp32 = recorded: the "
       "float32 run reproduces the model's own earlier eval (within 5e-5 on every table).", ""]
out.append("| model | " + " | ".join(f"Table {r} fp32 | int8 | Δ" for _, r in TABLES) +
           " | labels changed | fp32 margin < 0.05 | Δprob mean / max | fp32 = recorded |")
out.append("|---" * (1 + 3 * len(TABLES) + 4) + "|")
per_model = {}
for name in names:
    tables, classes, changed, n, dprob, close, reproduced = model_rows(name)
    per_model[name] = tables
    cells = [f"{tables[t][0]:.4f} | {tables[t][1]:.4f} | {tables[t][1] - tables[t][0]:+.4f}"
             for t, _ in TABLES]
    rep = "–" if reproduced is None else ("yes" if reproduced < 5e-5 else f"no ({reproduced:.4f})")
    out.append(f"| {name} | " + " | ".join(cells) + f" | {changed} of {n} | {close} | {dprob[0]:.4f} / {dprob[1]:.4f} | {rep} |")
out.append("")
out.append("Per-class F1 on Table I (⊥ C, ⊨ E, ⊭ N), float32 → int8:")
out.append("")
for name in names:
    _, classes, *_ = model_rows(name)
    out.append(f"- {name}: " + ", ".join(f"{c} {classes[c][0]:.3f} → {classes[c][1]:.3f}"
                                          for c in "CEN"))
seeds = [n for n in names if n.startswith("recipe-s")]
if len(seeds) > 1:
    out += ["", f"The offline recipe over its {len(seeds)} seeds (mean ± sd of macro-F1; Δ is "
            "the mean of the per-seed differences):", "",
            "| table | float32 | int8 | Δ (mean) | largest |Δ| |", "|---|---|---|---|---|"]
    for t, r in TABLES:
        f = [per_model[s][t][0] for s in seeds]
        q = [per_model[s][t][1] for s in seeds]
        d = [y - x for x, y in zip(f, q)]
        out.append(f"| {r} | {statistics.mean(f):.4f} ± {statistics.stdev(f):.4f} | "
                   f"{statistics.mean(q):.4f} ± {statistics.stdev(q):.4f} | "
                   f"{statistics.mean(d):+.4f} | {max(abs(x) for x in d):.4f} |")
print("\n".join(out))
