"""cohex.data against `cohex split` and the files it reads."""

import json

import pytest

import cohex


def test_split_is_the_cli_split(run_cli, coexp, tmp_path):
    run_cli("split", "--rf", coexp / "RoboFail_generated.json", "--cf",
            coexp / "CounterFactual_generated.json", "--out", tmp_path / "cli")
    parts = cohex.data.split(coexp / "RoboFail_generated.json",
                             coexp / "CounterFactual_generated.json", seed=0)
    for name in ("train", "val", "test"):
        assert parts[name] == cohex.data.read(tmp_path / "cli" / f"{name}.csv"), name
    # ... which is the authors' split (make_splits.py), row for row.
    assert parts["test"] == cohex.data.read(coexp / "preprocessed" / "test.csv")


def test_split_writes_the_cli_files(run_cli, coexp, tmp_path):
    run_cli("split", "--rf", coexp / "RoboFail_generated.json", "--cf",
            coexp / "CounterFactual_generated.json", "--seed", "3", "--out", tmp_path / "cli")
    cohex.data.split(coexp / "RoboFail_generated.json", coexp / "CounterFactual_generated.json",
                     seed=3, out=tmp_path / "py")
    for name in ("train.csv", "val.csv", "test.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()


def test_read_kinds(coexp, tmp_path):
    triplets = cohex.data.read(coexp / "CounterFactual_generated.json")
    raw = json.loads((coexp / "CounterFactual_generated.json").read_text())
    assert len(triplets) == len(raw)
    assert triplets[0]["task_id"] == raw[0]["task_id"]
    assert triplets[0]["plan_until_failure"] == raw[0]["plan_until_failure"]
    pairs = cohex.data.read(coexp / "preprocessed" / "test.csv")
    assert set(pairs[0]) == {"task_id", "task_type", "premise_type", "premise", "hypothesis",
                             "label"}
    assert cohex.data.kind(coexp / "preprocessed" / "test.csv") == "pairs"
    (tmp_path / "two.tsv").write_text("premise\thypothesis\na b\tc d\n")
    assert cohex.data.read(tmp_path / "two.tsv") == [{"premise": "a b", "hypothesis": "c d"}]
    (tmp_path / "p.jsonl").write_text('{"label": "E"}\n{"label": "N"}\n')
    assert cohex.data.read(tmp_path / "p.jsonl") == [{"label": "E"}, {"label": "N"}]


def test_write_round_trips(coexp, tmp_path):
    src = coexp / "preprocessed" / "val.csv"
    cohex.data.write_pairs(cohex.data.read(src), tmp_path / "val.csv")
    assert (tmp_path / "val.csv").read_bytes() == src.read_bytes()


def test_bad_input_raises_the_cli_message(run_cli, tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"premise": "a", "hypothesis": "b", "label": "X"}\n')
    r = run_cli("data", "stats", bad, check=False)
    assert r.returncode == 2
    with pytest.raises(cohex.UserError) as e:
        cohex.data.read(bad)
    assert str(e.value) and str(e.value) in r.stderr
    with pytest.raises(cohex.UserError, match="no such file"):
        cohex.data.read(tmp_path / "missing.json")


def test_to_pandas(coexp):
    pandas = pytest.importorskip("pandas")
    frame = cohex.data.to_pandas(cohex.data.read(coexp / "preprocessed" / "test.csv"))
    assert isinstance(frame, pandas.DataFrame) and len(frame) == 364
