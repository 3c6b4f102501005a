"""cohex.explain against `cohex explain`."""

import json

import pytest

import cohex


@pytest.fixture(scope="module")
def episodes(run_cli, datagen_config, tmp_path_factory):
    path = tmp_path_factory.mktemp("episodes") / "episodes.json"
    run_cli("datagen", "--config", datagen_config, "--episodes", "--count", 2, "--seed", 4,
            "--out", path)
    return path


def test_explanation_equals_the_cli(run_cli, episodes, fixtures, tmp_path):
    model = fixtures / "deberta-v3-tiny"
    run_cli("explain", "--episode", episodes, "--index", 1, "--model", model, "--out",
            tmp_path / "cli")
    got = cohex.explain(episodes, cohex.Model(model), index=1)
    assert got["explanation"] == json.loads((tmp_path / "cli" / "explanation.json").read_text())
    assert got["svg"] == (tmp_path / "cli" / "explanation.svg").read_text()
    assert got["svg"].startswith("<svg") or "<svg" in got["svg"][:200]
    assert got["summary"]["outcome"]
    # One episode as a dict gives the same explanation.
    # One episode as a dict gives the same explanation; only where it was read from differs.
    one = json.loads(episodes.read_text())[1]
    from_dict = cohex.explain(one, model)["explanation"]

    def without_source(doc):
        doc = {k: v for k, v in doc.items() if k not in ("episode_file", "index")}
        doc["episode"] = {k: v for k, v in doc["episode"].items() if k != "source"}
        return doc

    assert without_source(from_dict) == without_source(got["explanation"])


def test_bad_index_raises_the_cli_message(run_cli, episodes, fixtures, tmp_path):
    model = fixtures / "deberta-v3-tiny"
    r = run_cli("explain", "--episode", episodes, "--index", 9, "--model", model, "--out",
                tmp_path / "cli", check=False)
    assert r.returncode == 2
    with pytest.raises(cohex.UserError) as e:
        cohex.explain(episodes, model, index=9)
    assert str(e.value) in r.stderr
