#!/usr/bin/env python3
"""Round 6's selection table (run_folds.sh): per fold and pooled over the 138 held-out RoboFail
pairs, macro-F1 and accuracy of the fold's model alone, with the rule checker's templates first
(--rules-first) and with its free-text reader too (--rules-first --rules-free-text), and how
many pairs the checker labelled. Usage: summarize_folds.py [RUNS_DIR [TAG]] (TAG: the runs'
prefix, ft20 for round 6, ft20-rf3 for round 7)"""
import csv
import json
import os
import sys

LABELS = ("C", "E", "N")


def macro_f1(gold, pred):
    f1s = []
    for c in LABELS:
        tp = sum(g == c and p == c for g, p in zip(gold, pred))
        fp = sum(g != c and p == c for g, p in zip(gold, pred))
        fn = sum(g == c and p != c for g, p in zip(gold, pred))
        f1s.append(2 * tp / (2 * tp + fp + fn) if tp else 0.0)
    return sum(f1s) / len(f1s)


def main():
    runs = sys.argv[1] if len(sys.argv) > 1 else "experiments/offline/runs/folds"
    tag = sys.argv[2] if len(sys.argv) > 2 else "ft20"
    csv.field_size_limit(10**8)
    pooled = {m: ([], [], 0) for m in ("model", "rules", "free-text")}
    print("| fold | pairs | model | templates first | free text first | read (templates / free text) |")
    print("|---|---|---|---|---|---|")
    for fold in "abc":
        with open(os.path.join(runs, "data", "fold-%s.tsv" % fold), newline="") as f:
            gold = [r["label"] for r in csv.DictReader(f, delimiter="\t")]
        cells, reads = [], []
        for mode, sub in (("model", "fold-model"), ("rules", "fold-rules"),
                          ("free-text", "fold-free-text")):
            path = os.path.join(runs, "%s-minus-%s" % (tag, fold), sub, "predictions.jsonl")
            with open(path) as f:
                rows = [json.loads(line) for line in f if line.strip()]
            pred = [r["label"] for r in rows]
            read = sum(bool(r.get("rule_read")) for r in rows)
            g, p, n = pooled[mode]
            pooled[mode] = (g + gold, p + pred, n + read)
            acc = sum(a == b for a, b in zip(gold, pred)) / len(gold)
            cells.append("%.3f (acc %.3f)" % (macro_f1(gold, pred), acc))
            if mode != "model":
                reads.append(str(read))
        print("| %s | %d | %s | %s |" % (fold, len(gold), " | ".join(cells), " / ".join(reads)))
    cells, reads = [], []
    for mode in ("model", "rules", "free-text"):
        g, p, n = pooled[mode]
        acc = sum(a == b for a, b in zip(g, p)) / len(g)
        cells.append("%.3f (acc %.3f)" % (macro_f1(g, p), acc))
        if mode != "model":
            reads.append(str(n))
    print("| pooled | %d | %s | %s |" % (len(pooled["model"][0]), " | ".join(cells), " / ".join(reads)))


if __name__ == "__main__":
    main()
