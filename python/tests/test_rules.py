"""cohex.rules.label against `cohex rules`."""

import cohex


def test_labels_equal_the_cli(run_cli, test_pairs, tmp_path):
    run_cli("rules", "--data", test_pairs, "--out", tmp_path / "rules.jsonl")
    cli = cohex.data.read(tmp_path / "rules.jsonl")
    assert cohex.rules.label(test_pairs) == cli
    # The same pairs as dicts, and without their gold labels (the checker reads the text).
    pairs = cohex.data.read(test_pairs)
    assert cohex.rules.label(pairs) == cli
    unlabelled = [{k: v for k, v in p.items() if k != "label"} for p in pairs]
    assert cohex.rules.label(unlabelled) == cli
    assert {r["label"] for r in cli} <= {"C", "E", "N"}
    assert any(r["rule_read"] for r in cli) and any(not r["rule_read"] for r in cli)


def test_free_text_equals_the_cli(run_cli, coexp, tmp_path):
    data = coexp / "RoboFail_generated.json"
    run_cli("rules", "--data", data, "--free-text", "--out", tmp_path / "rules.jsonl")
    assert cohex.rules.label(data, free_text=True) == cohex.data.read(tmp_path / "rules.jsonl")
