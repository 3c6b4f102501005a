#!/usr/bin/env python3
"""Context for the fold measurement of held-out explanations (results.md, last section): a bag-of-n-grams logistic regression on the same
folds. TF-IDF of word 1-3-grams of "premise hypothesis" (smooth idf, l2-normalised rows, as
scikit-learn's TfidfVectorizer defaults), multinomial logistic regression with an L2 penalty of
1/(2C)·|w|² beside the summed log loss, C = 100 (the brief's TF-IDF baseline: C=100, trigrams);
fit by full-batch gradient descent with Adagrad steps (pure Python: Debian's python3 here has no
numpy or scikit-learn, so it approximates, not reproduces, scikit-learn's lbfgs fit). Fit on
train-minus-F.tsv (CounterFactual and the other RoboFail pairs), scored on fold-F.tsv, for every
fold of a grouping; pooled macro-F1 as summarize_folds.py. Deterministic (no randomness).
Usage: bow_folds.py [DATA_DIR [FOLDS [EPOCHS]]] (FOLDS abc or xyz; default data dir
experiments/offline/runs/folds/data, FOLDS abc, EPOCHS 300)."""
import csv
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from summarize_folds import LABELS, macro_f1  # noqa: E402  (one macro-F1 for both tables)

C_REG = 100.0


def grams(text):
    words = re.findall(r"(?u)\b\w\w+\b", text.lower())  # TfidfVectorizer's token pattern
    out = []
    for n in (1, 2, 3):
        out += [" ".join(words[i:i + n]) for i in range(len(words) - n + 1)]
    return out


def read(path):
    csv.field_size_limit(10**8)
    with open(path, newline="") as f:
        return list(csv.DictReader(f, delimiter="\t"))


def tfidf(train_docs, docs):
    df = {}
    for d in train_docs:
        for g in set(d):
            df[g] = df.get(g, 0) + 1
    n = len(train_docs)
    idf = {g: math.log((1 + n) / (1 + c)) + 1 for g, c in df.items()}
    rows = []
    for d in docs:
        tf = {}
        for g in d:
            if g in idf:
                tf[g] = tf.get(g, 0) + 1
        v = {g: c * idf[g] for g, c in tf.items()}
        norm = math.sqrt(sum(x * x for x in v.values())) or 1.0
        rows.append({g: x / norm for g, x in v.items()})
    return rows


def fit(rows, ys, epochs):
    w = {c: {} for c in LABELS}
    b = {c: 0.0 for c in LABELS}
    hist = {c: {} for c in LABELS}
    hb = {c: 1e-8 for c in LABELS}
    lr = 0.5
    for _ in range(epochs):
        grad = {c: {} for c in LABELS}
        gb = {c: 0.0 for c in LABELS}
        for x, y in zip(rows, ys):
            s = {c: b[c] + sum(w[c].get(g, 0.0) * v for g, v in x.items()) for c in LABELS}
            m = max(s.values())
            z = sum(math.exp(s[c] - m) for c in LABELS)
            for c in LABELS:
                d = math.exp(s[c] - m) / z - (1.0 if c == y else 0.0)
                gb[c] += d
                gc = grad[c]
                for g, v in x.items():
                    gc[g] = gc.get(g, 0.0) + d * v
        for c in LABELS:
            wc, gc, hc = w[c], grad[c], hist[c]
            for g in set(wc) | set(gc):
                gr = gc.get(g, 0.0) + wc.get(g, 0.0) / C_REG
                hc[g] = hc.get(g, 1e-8) + gr * gr
                wc[g] = wc.get(g, 0.0) - lr * gr / math.sqrt(hc[g])
            hb[c] += gb[c] * gb[c]
            b[c] -= lr * gb[c] / math.sqrt(hb[c])
    return w, b


def predict(w, b, x):
    return max(LABELS, key=lambda c: b[c] + sum(w[c].get(g, 0.0) * v for g, v in x.items()))


def main():
    data = sys.argv[1] if len(sys.argv) > 1 else "experiments/offline/runs/folds/data"
    folds = sys.argv[2] if len(sys.argv) > 2 else "abc"
    epochs = int(sys.argv[3]) if len(sys.argv) > 3 else 300
    gold_all, pred_all = [], []
    print("| fold | pairs | TF-IDF 1-3-gram LR, C=100 |")
    print("|---|---|---|")
    for fold in folds:
        train = read(os.path.join(data, "train-minus-%s.tsv" % fold))
        held = read(os.path.join(data, "fold-%s.tsv" % fold))
        tdocs = [grams(r["premise"] + " " + r["hypothesis"]) for r in train]
        hdocs = [grams(r["premise"] + " " + r["hypothesis"]) for r in held]
        w, b = fit(tfidf(tdocs, tdocs), [r["label"] for r in train], epochs)
        gold = [r["label"] for r in held]
        pred = [predict(w, b, x) for x in tfidf(tdocs, hdocs)]
        acc = sum(g == p for g, p in zip(gold, pred)) / len(gold)
        print("| %s | %d | %.3f (acc %.3f) |" % (fold, len(gold), macro_f1(gold, pred), acc))
        gold_all += gold
        pred_all += pred
    acc = sum(g == p for g, p in zip(gold_all, pred_all)) / len(gold_all)
    print("| pooled | %d | %.3f (acc %.3f) |" % (len(gold_all), macro_f1(gold_all, pred_all), acc))


if __name__ == "__main__":
    main()
