#!/usr/bin/env python3
"""Round 6's selection table (run_folds.sh): per fold and pooled over the 138 held-out RoboFail
pairs, macro-F1 and accuracy of the fold's model alone, with the rule checker's templates first
(--rules-first) and with its free-text reader too (--rules-first --rules-free-text), and how
many pairs the checker labelled. Usage: summarize_folds.py [RUNS_DIR [TAG [SEEDS]]] (TAG: the
runs' prefix, ft20 for round 6, ft20-rf3 for round 7; SEEDS: comma-separated fine-tuning seeds
of run_folds.sh's SEEDS, default 0). With several seeds every cell is the mean ± sd over seeds
of the macro-F1 (pooled: of each seed's pooled macro-F1). FOLDS (4th argument, default abc): the
fold names, xyz for run_folds.sh's GROUPING=explanation."""
import csv
import json
import os
import statistics
import sys

LABELS = ("C", "E", "N")
MODES = (("model", "fold-model"), ("rules", "fold-rules"), ("free-text", "fold-free-text"))


def macro_f1(gold, pred):
    f1s = []
    for c in LABELS:
        tp = sum(g == c and p == c for g, p in zip(gold, pred))
        fp = sum(g != c and p == c for g, p in zip(gold, pred))
        fn = sum(g == c and p != c for g, p in zip(gold, pred))
        f1s.append(2 * tp / (2 * tp + fp + fn) if tp else 0.0)
    return sum(f1s) / len(f1s)


def run_dir(runs, tag, fold, seed):
    base = os.path.join(runs, "%s-minus-%s" % (tag, fold))
    return base if seed == 0 else base + "-seed%d" % seed


def score_seed(runs, tag, seed, golds, folds):
    """{fold or 'pooled': {mode: (macro_f1, accuracy, read)}} for one seed."""
    out = {}
    pooled = {m: ([], [], 0) for m, _ in MODES}
    for fold in folds:
        gold = golds[fold]
        out[fold] = {}
        for mode, sub in MODES:
            path = os.path.join(run_dir(runs, tag, fold, seed), sub, "predictions.jsonl")
            with open(path) as f:
                rows = [json.loads(line) for line in f if line.strip()]
            if len(rows) != len(gold):
                sys.exit("%s: %d predictions for %d pairs" % (path, len(rows), len(gold)))
            pred = [r["label"] for r in rows]
            read = sum(bool(r.get("rule_read")) for r in rows)
            g, p, n = pooled[mode]
            pooled[mode] = (g + gold, p + pred, n + read)
            acc = sum(a == b for a, b in zip(gold, pred)) / len(gold)
            out[fold][mode] = (macro_f1(gold, pred), acc, read)
    out["pooled"] = {}
    for mode, _ in MODES:
        g, p, n = pooled[mode]
        out["pooled"][mode] = (macro_f1(g, p), sum(a == b for a, b in zip(g, p)) / len(g), n)
    return out


def main():
    runs = sys.argv[1] if len(sys.argv) > 1 else "experiments/offline/runs/folds"
    tag = sys.argv[2] if len(sys.argv) > 2 else "ft20"
    seeds = [int(s) for s in (sys.argv[3] if len(sys.argv) > 3 else "0").split(",")]
    folds = sys.argv[4] if len(sys.argv) > 4 else "abc"
    csv.field_size_limit(10**8)
    golds = {}
    for fold in folds:
        with open(os.path.join(runs, "data", "fold-%s.tsv" % fold), newline="") as f:
            golds[fold] = [r["label"] for r in csv.DictReader(f, delimiter="\t")]
    scores = [score_seed(runs, tag, s, golds, folds) for s in seeds]
    print("| fold | pairs | model | templates first | free text first | read (templates / free text) |")
    print("|---|---|---|---|---|---|")
    for row in list(folds) + ["pooled"]:
        n = sum(len(g) for g in golds.values()) if row == "pooled" else len(golds[row])
        cells, reads = [], []
        for mode, _ in MODES:
            f1 = [s[row][mode][0] for s in scores]
            acc = [s[row][mode][1] for s in scores]
            if len(scores) == 1:
                cells.append("%.3f (acc %.3f)" % (f1[0], acc[0]))
            else:
                cells.append("%.3f ± %.3f (acc %.3f)" % (statistics.mean(f1), statistics.stdev(f1),
                                                         statistics.mean(acc)))
            if mode != "model":
                reads.append(str(scores[0][row][mode][2]))
        print("| %s | %d | %s | %s |" % (row, n, " | ".join(cells), " / ".join(reads)))
    if len(scores) > 1:
        print("\nseeds %s; pooled model macro-F1 per seed: %s" % (
            ",".join(map(str, seeds)),
            " / ".join("%.3f" % s["pooled"]["model"][0] for s in scores)))


if __name__ == "__main__":
    main()
