#!/usr/bin/env python3
"""The offline recipe's selection set for free-text levers: train.csv's 138 RoboFail pairs in three folds
grouped by task type (validation holds 11 RoboFail pairs, 10 of whose records are also in
train.csv, so it measures memory, not reading). For each fold F writes
  train-minus-F.tsv  train.csv without F's RoboFail pairs (its counterfactual pairs stay), and
  fold-F.tsv         F's RoboFail pairs, and, with ROBOFAIL_COPIES K > 1,
  train-minus-F-rfK.tsv  train-minus-F.tsv with each RoboFail pair K times in its place (round 7:
                     does weighting the free-text pairs up in fine-tuning help on unseen tasks?).
With GROUPING "explanation" (a measurement, no selection) the folds are x, y and z
instead: train.csv's distinct RoboFail explanations, each task type's shuffled with a fixed seed
and dealt round-robin, so every fold holds every task type and no explanation is in two folds;
the fold model has seen the task types' other free text, not the fold's.
Usage: make_folds.py COEXP_PREPROCESSED_DIR OUT_DIR [ROBOFAIL_COPIES [GROUPING]]
(GROUPING: "task" (default, folds a, b, c) or "explanation" (folds x, y, z))"""
import csv
import os
import random
import sys

FOLDS = {
    "a": {"make coffee", "toast bread"},
    "b": {"heat potato", "boil water"},
    "c": {"water plant", "switch devices", "cook egg"},
}


def main():
    src, out = sys.argv[1], sys.argv[2]
    copies = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    grouping = sys.argv[4] if len(sys.argv) > 4 else "task"
    if grouping not in ("task", "explanation"):
        sys.exit("make_folds.py: GROUPING must be task or explanation, got %r" % grouping)
    os.makedirs(out, exist_ok=True)
    csv.field_size_limit(10**8)
    with open(os.path.join(src, "train.csv"), newline="") as f:
        reader = csv.DictReader(f, delimiter="\t")
        fields, rows = reader.fieldnames, list(reader)
    def robofail(r):
        return "autogen" not in r["task_id"]

    # The fold of each RoboFail row, by its task type or by its explanation.
    key = "task_type"
    fold_of = {t: name for name, types in FOLDS.items() for t in types}
    if grouping == "explanation":
        key = "hypothesis"
        by_type = {}
        for r in rows:
            if robofail(r):
                by_type.setdefault(r["task_type"], set()).add(r["hypothesis"])
        fold_of = {}
        rng = random.Random(21)
        for task_type in sorted(by_type):
            texts = sorted(by_type[task_type])
            rng.shuffle(texts)
            for i, text in enumerate(texts):
                # An explanation used by two task types keeps its first fold.
                fold_of.setdefault(text, "xyz"[i % 3])

    for name in sorted(set(fold_of.values())):
        def held(r):
            return robofail(r) and fold_of.get(r[key]) == name
        files = [("train-minus-%s.tsv" % name, lambda r: not held(r), 1),
                 ("fold-%s.tsv" % name, held, 1)]
        if copies > 1:
            files.append(("train-minus-%s-rf%d.tsv" % (name, copies), lambda r: not held(r),
                          copies))
        for fname, keep, k in files:
            tmp = os.path.join(out, fname + ".tmp")
            with open(tmp, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=fields, delimiter="\t", lineterminator="\n")
                w.writeheader()
                n = 0
                for r in rows:
                    if keep(r):
                        for _ in range(k if robofail(r) else 1):
                            w.writerow(r)
                            n += 1
            os.replace(tmp, os.path.join(out, fname))
            print(fname, n)


if __name__ == "__main__":
    main()
