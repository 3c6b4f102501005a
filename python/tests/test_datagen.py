"""cohex.datagen against `cohex datagen` and `cohex data stats CONFIG`."""

import json
import os
import signal
import threading

import pytest

import cohex


@pytest.mark.parametrize("name", ["t.json", "t.jsonl"])
def test_generate_writes_the_cli_bytes(run_cli, datagen_config, tmp_path, name):
    run_cli("datagen", "--config", datagen_config, "--count", 40, "--seed", 5, "--out",
            tmp_path / ("cli-" + name))
    triplets = cohex.datagen.generate(datagen_config, count=40, seed=5,
                                      out=tmp_path / ("py-" + name))
    assert (tmp_path / ("py-" + name)).read_bytes() == (tmp_path / ("cli-" + name)).read_bytes()
    assert triplets == cohex.data.read(tmp_path / ("cli-" + name))
    assert len(triplets) == 40
    # Written back by the package: the same bytes again.
    cohex.data.write_triplets(triplets, tmp_path / ("again-" + name))
    assert (tmp_path / ("again-" + name)).read_bytes() == (tmp_path / ("cli-" + name)).read_bytes()


def test_config_as_a_dict(datagen_config):
    doc = json.loads(datagen_config.read_text())
    here = os.getcwd()
    os.chdir(datagen_config.parent)  # a dict's relative task folders resolve against the cwd
    try:
        from_dict = cohex.datagen.generate(doc, count=20, seed=1)
    finally:
        os.chdir(here)
    assert from_dict == cohex.datagen.generate(datagen_config, count=20, seed=1)


def test_stream_yields_the_records(datagen_config):
    assert list(cohex.datagen.stream(datagen_config, count=20, seed=2)) == \
        cohex.datagen.generate(datagen_config, count=20, seed=2)


def test_space_equals_data_stats(run_cli, datagen_config):
    cli = json.loads(run_cli("data", "stats", datagen_config, "--json").stdout)
    assert cohex.datagen.space(datagen_config) == cli
    assert cli["max_count"] > 0


def test_count_beyond_the_space_raises_the_cli_message(run_cli, datagen_config, tmp_path):
    big = cohex.datagen.space(datagen_config)["max_count"] + 1
    r = run_cli("datagen", "--config", datagen_config, "--count", big, "--out",
                tmp_path / "x.json", check=False)
    assert r.returncode == 2
    with pytest.raises(cohex.UserError) as e:
        cohex.datagen.generate(datagen_config, count=big, out=tmp_path / "y.json")
    assert str(e.value) in r.stderr
    assert not (tmp_path / "y.json").exists()


def test_ctrl_c_interrupts_generate(datagen_config, tmp_path):
    # SIGINT to this process a moment after the run starts: KeyboardInterrupt, nothing written.
    count = cohex.datagen.space(datagen_config)["max_count"]
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        cohex.datagen.generate(datagen_config, count=count, out=tmp_path / "big.json")
    timer.join()
    assert not (tmp_path / "big.json").exists()


def test_ctrl_c_interrupts_a_scale_run_with_workers(tmp_path):
    # The "scale" generator streams to a temporary sibling of `out` from worker threads: the
    # interrupt stops them, and neither the file nor its temporary sibling is left.
    config = os.path.join(os.path.dirname(__file__), "..", "..", "configs", "datagen",
                          "paper-cf-scale.json")
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        cohex.datagen.generate(config, count=100000, workers=2, out=tmp_path / "scale.jsonl")
    timer.join()
    assert list(tmp_path.iterdir()) == []
