#!/usr/bin/env python3
"""The summary table of the offline ablations from their committed results.json.

One row per ablation row (the reference, Ours (offline), once): Table I and Table IV macro-F1
as mean ± sd over seeds, the effect against Ours with its paired bootstrap CI (results.json's
"effect", written by cohex experiment), and the training wall time per run. Ablations without
results yet are listed as not run. Prints markdown for experiments/README.md.

    python3 experiments/summarize_offline_ablations.py
"""
import json
import os
import sys

ABLATIONS = ["no-counterfactual", "no-robofail", "label-smoothing", "data-size", "per-family",
             "generated-vs-authors-cf", "bf16"]


def cell(sub):
    m = sub["macro_f1"]
    return f"{m['mean']:.3f} ± {m['std']:.3f}"


def effect(sys_, subset):
    e = sys_.get("effect", {}).get(subset)
    if not e:
        return "–"
    s = f"{e['delta_macro_f1']:+.3f}"
    if "ci95" in e:
        s += f" [{e['ci95'][0]:+.3f}, {e['ci95'][1]:+.3f}]"
    return s


def seconds(sys_):
    v = [x for x in sys_.get("train_seconds", []) if x is not None]
    return f"{sum(v) / len(v):.0f}" if v else "–"


def main():
    root = os.path.dirname(os.path.abspath(__file__))
    rows, missing, reference = [], [], None
    for name in ABLATIONS:
        path = os.path.join(root, f"ablation-{name}-offline", "results.json")
        if not os.path.exists(path):
            missing.append(name)
            continue
        res = json.load(open(path))
        config = os.path.join(root, "..", "configs", "ablations", "offline", f"{name}.json")
        wanted = len(json.load(open(config))["seeds"])
        if any(not s.get("skipped") and len(s["subsets"]["all"]["macro_f1"]["values"]) < wanted
               for s in res["systems"]):
            missing.append(name + " (partial)")  # fewer seeds than the committed config
            continue
        for s in res["systems"]:
            if s.get("skipped"):
                continue
            seeds = len(s["subsets"]["all"]["macro_f1"]["values"])
            if "effect" not in s:
                if reference is None:
                    reference = (s["name"], seeds, cell(s["subsets"]["all"]),
                                 cell(s["subsets"]["unseen"]), seconds(s), name)
                continue
            rows.append((name, s["name"], seeds, cell(s["subsets"]["all"]), effect(s, "all"),
                         cell(s["subsets"]["unseen"]), effect(s, "unseen"), seconds(s)))
    out = ["| Ablation | Row | Seeds | Table I | Δ Table I [95% CI] | Table IV | Δ Table IV [95% CI] "
           "| training s/run |", "|---|---|---|---|---|---|---|---|"]
    if reference:
        n, seeds, t1, t4, sec, where = reference
        out.append(f"| (reference) | {n} | {seeds} | {t1} | – | {t4} | – | {sec} |")
    for r in rows:
        out.append("| " + " | ".join(str(x) for x in r) + " |")
    print("\n".join(out))
    if missing:
        print("\nNot run yet: " + ", ".join(missing) + ".")
    return 0


if __name__ == "__main__":
    sys.exit(main())
