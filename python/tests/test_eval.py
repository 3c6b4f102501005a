"""cohex.eval against `cohex eval --predictions` and scikit-learn."""

import json
import random

import numpy as np
import pytest

import cohex


@pytest.fixture(scope="module")
def random_labels(test_pairs):
    rng = random.Random(7)
    return [rng.choice("CEN") for _ in cohex.data.read(test_pairs)]


def test_report_equals_the_cli(run_cli, test_pairs, random_labels, tmp_path):
    predictions = tmp_path / "p.jsonl"
    predictions.write_text("".join(json.dumps({"label": x}) + "\n" for x in random_labels))
    run_cli("eval", "--data", test_pairs, "--predictions", predictions, "--out", tmp_path / "e")
    cli = json.loads((tmp_path / "e" / "report.json").read_text())
    assert cohex.eval.report(test_pairs, random_labels) == cli
    assert cohex.eval.report(cohex.data.read(test_pairs), predictions) == cli
    names = set(cli["subsets"])
    assert {"all", "plan", "observation", "unseen", "triplet", "source:robofail"} <= names
    assert any(n.startswith("family:") for n in names)


def test_novel_subset_with_training_pairs(coexp, test_pairs, random_labels):
    r = cohex.eval.report(test_pairs, random_labels, train=coexp / "preprocessed" / "train.csv")
    assert r["subsets"]["novel"]["n"] == 364 - 91  # 91 test pairs are also training pairs


def test_metrics_equal_scikit_learn(test_pairs, random_labels):
    metrics = pytest.importorskip("sklearn.metrics")
    gold = [p["label"] for p in cohex.data.read(test_pairs)]
    r = cohex.eval.report(test_pairs, random_labels)["subsets"]["all"]
    assert r["accuracy"] == pytest.approx(metrics.accuracy_score(gold, random_labels), abs=1e-12)
    assert r["macro_f1"] == pytest.approx(
        metrics.f1_score(gold, random_labels, average="macro"), abs=1e-12)
    assert r["weighted_f1"] == pytest.approx(
        metrics.f1_score(gold, random_labels, average="weighted"), abs=1e-12)
    p, rec, f1, support = metrics.precision_recall_fscore_support(gold, random_labels,
                                                                  labels=["C", "E", "N"])
    for i, c in enumerate("CEN"):
        assert r["per_class"][c]["precision"] == pytest.approx(p[i], abs=1e-12)
        assert r["per_class"][c]["recall"] == pytest.approx(rec[i], abs=1e-12)
        assert r["per_class"][c]["f1"] == pytest.approx(f1[i], abs=1e-12)
        assert r["per_class"][c]["support"] == support[i]
    matrix = metrics.confusion_matrix(gold, random_labels, labels=["C", "E", "N"])
    assert np.array_equal(np.array(r["confusion"]["matrix"]), matrix)


def test_tables_markdown(test_pairs, random_labels):
    report = cohex.eval.report(test_pairs, random_labels)
    md = cohex.eval.tables_markdown(report, system_name="random")
    for table in ("Table I", "Table II", "Table III", "Table IV"):
        assert table in md
    assert "| **random** (this run) |" in md
    assert "Ours (paper" not in md  # the paper's rows only for its split
    assert "Ours (paper" in cohex.eval.tables_markdown(report, paper_split=True)


def test_wrong_count_raises_the_cli_message(run_cli, test_pairs, tmp_path):
    predictions = tmp_path / "p.jsonl"
    predictions.write_text('{"label": "E"}\n')
    r = run_cli("eval", "--data", test_pairs, "--predictions", predictions, "--out",
                tmp_path / "e", check=False)
    assert r.returncode == 2
    with pytest.raises(cohex.UserError) as e:
        cohex.eval.report(test_pairs, predictions)
    assert str(e.value) in r.stderr
