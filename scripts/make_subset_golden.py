#!/usr/bin/env python3
"""Writes eval/testdata/subset_report.json: scikit-learn's metrics on the report's subsets.

eval/report_test.cpp evaluates the same rows with cohex::eval::evaluate and compares every
subset to 1e-12. The subsets are selected here from their definitions, independently of the
C++ code:
  novel                  rows whose (premise, hypothesis) is not a training pair;
  source:robofail        rows whose task_id does not contain "autogen";
  source:counterfactual  rows whose task_id contains "autogen";
  family:<suffix>        counterfactual rows by the task_id suffix after "autogen_".
The rows are synthetic (no data of the authors): 160 pairs, a third RoboFail-style, the rest
counterfactual over the ten families, with repeated premise/hypothesis texts so that some rows
are training pairs and some are not.

Needs scikit-learn (Debian: apt-get install python3-sklearn; run with /usr/bin/python3).
Usage: /usr/bin/python3 scripts/make_subset_golden.py > eval/testdata/subset_report.json
"""

import json
import sys

import sklearn

from make_sklearn_golden import LABELS, lcg_labels, noisy_copy, report

FAMILIES = ["action-failed", "blocking", "dropped", "missing", "wrong_order"]
TASKS = [("boilWater", "boil water"), ("heatPotato", "heat potato"), ("makeSalad", "make salad")]


def lcg(seed):
    state = seed
    while True:
        state = (1103515245 * state + 12345) % (2**31)
        yield state >> 16  # the low bits of an LCG cycle quickly


def rows():
    draw = lcg(17)
    gold = lcg_labels(23, 160, [85, 115, 164])
    out = []
    for i in range(160):
        code, words = TASKS[next(draw) % len(TASKS)]
        if next(draw) % 3 == 0:
            task_id = f"{code}-{i % 9}_gt_step_{i}_gt_exp"
        else:
            family = FAMILIES[next(draw) % len(FAMILIES)]
            variant = "e" if next(draw) % 2 == 0 else "c"
            task_id = f"{code}-r{i % 11}-autogen_{family}_{variant}"
        out.append({
            "task_id": task_id,
            "task_type": words,
            "premise_type": "plan" if i % 2 == 0 else "observation",
            "premise": f"premise {next(draw) % 30}",
            "hypothesis": f"hypothesis {next(draw) % 4}",
            "label": gold[i],
        })
    return out


def main():
    data = rows()
    predicted = noisy_copy([r["label"] for r in data], 31, 650)
    draw = lcg(5)
    training = sorted({(f"premise {next(draw) % 30}", f"hypothesis {next(draw) % 4}")
                       for _ in range(45)})
    train_set = set(training)

    subsets = {}

    def add(name, i):
        subsets.setdefault(name, []).append(i)

    for i, r in enumerate(data):
        if (r["premise"], r["hypothesis"]) not in train_set:
            add("novel", i)
        if "autogen" in r["task_id"]:
            add("source:counterfactual", i)
            add("family:" + r["task_id"].split("autogen_", 1)[1], i)
        else:
            add("source:robofail", i)

    doc = {
        "generator": "scripts/make_subset_golden.py",
        "sklearn_version": sklearn.__version__,
        "data": data,
        "predicted": "".join(predicted),
        "training_pairs": [list(t) for t in training],
        "subsets": {
            name: report([data[i]["label"] for i in idx], [predicted[i] for i in idx])
            for name, idx in sorted(subsets.items())
        },
    }
    json.dump(doc, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
