#!/usr/bin/env python3
"""Writes eval/testdata/sklearn_report.json, scikit-learn's metrics on fixed label lists.

eval/metrics_test.cpp recomputes every case with cohex::eval::compute_metrics and compares each
field to 1e-12, so that cohex's numbers carry scikit-learn's semantics (the authors evaluated
in Python): labels fixed to ["C", "E", "N"], zero_division=0, confusion rows gold, columns
predicted.

Needs scikit-learn (Debian: apt-get install python3-sklearn; run with /usr/bin/python3 if
another python3 comes first on PATH). The tests themselves do not need it.

Usage: /usr/bin/python3 scripts/make_sklearn_golden.py > eval/testdata/sklearn_report.json
"""

import json
import sys

import sklearn
from sklearn.metrics import accuracy_score, confusion_matrix, f1_score
from sklearn.metrics import precision_recall_fscore_support

LABELS = ["C", "E", "N"]


def lcg_labels(seed, n, weights):
    """n labels from a tiny linear congruential generator (no numpy RNG: stable forever)."""
    total = sum(weights)
    state = seed
    out = []
    for _ in range(n):
        state = (1103515245 * state + 12345) % (2**31)
        r = state % total
        for label, w in zip(LABELS, weights):
            if r < w:
                out.append(label)
                break
            r -= w
    return out


def noisy_copy(gold, seed, keep_per_mille):
    """gold with some labels replaced, deterministically."""
    state = seed
    out = []
    for g in gold:
        state = (1103515245 * state + 12345) % (2**31)
        if state % 1000 < keep_per_mille:
            out.append(g)
        else:
            out.append(LABELS[(state // 1000) % 3])
    return out


def cases():
    gold_364 = lcg_labels(7, 364, [85, 115, 164])  # the class balance of the paper's test set
    yield "random_364_noisy", gold_364, noisy_copy(gold_364, 11, 700)
    gold_80 = lcg_labels(3, 80, [1, 1, 2])
    yield "random_80_weak", gold_80, lcg_labels(5, 80, [1, 3, 1])
    yield "hand_small", list("CCEENNNE"), list("CENENNCE")
    yield "never_predicted_C", list("CCEENN"), list("EEENNN")
    yield "absent_from_gold_E", list("CCNNN"), list("CENEN")
    yield "absent_from_both_C", list("EENNE"), list("ENNNE")
    yield "perfect", list("CENCEN"), list("CENCEN")
    yield "all_wrong", list("CEN"), list("ENC")
    yield "single", ["N"], ["N"]


def report(gold, pred):
    p, r, f, s = precision_recall_fscore_support(gold, pred, labels=LABELS, zero_division=0)
    return {
        "n": len(gold),
        "accuracy": accuracy_score(gold, pred),
        "macro_f1": f1_score(gold, pred, labels=LABELS, average="macro", zero_division=0),
        "weighted_f1": f1_score(gold, pred, labels=LABELS, average="weighted", zero_division=0),
        "per_class": {
            label: {"precision": float(p[i]), "recall": float(r[i]), "f1": float(f[i]),
                    "support": int(s[i])}
            for i, label in enumerate(LABELS)
        },
        "confusion": {"labels": LABELS,
                      "matrix": confusion_matrix(gold, pred, labels=LABELS).tolist()},
    }


def main():
    doc = {
        "generator": "scripts/make_sklearn_golden.py",
        "sklearn_version": sklearn.__version__,
        "cases": [
            {"name": name, "gold": "".join(gold), "predicted": "".join(pred),
             "report": report(gold, pred)}
            for name, gold, pred in cases()
        ],
    }
    json.dump(doc, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
