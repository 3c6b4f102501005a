"""cohex.Model against `cohex predict` and `cohex tokenize`, the GIL and Ctrl-C."""

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import cohex


@pytest.fixture(scope="module")
def deberta(fixtures):
    return cohex.Model(fixtures / "deberta-v3-tiny", threads=1)


@pytest.mark.parametrize("name", ["deberta-v3-tiny", "bert-tiny", "roberta-tiny"])
def test_probabilities_equal_the_cli_bit_for_bit(run_cli, fixtures, test_pairs, tmp_path, name):
    out = tmp_path / "p.jsonl"
    run_cli("predict", "--model", fixtures / name, "--data", test_pairs, "--batch-size", 8,
            "--max-length", 128, "--out", out, "--threads", 1)
    cli = cohex.data.read(out)
    model = cohex.Model(fixtures / name, threads=1)
    got = model.predict(test_pairs, batch_size=8, max_length=128)
    keys = model.keys
    want = np.array([[row["probs"][k] for k in keys] for row in cli], dtype=np.float64)
    assert got.probs.dtype == np.float32 and got.probs.shape == (len(cli), len(keys))
    assert np.array_equal(got.probs.astype(np.float64), want)  # exact: the same float32s
    assert np.array_equal(got.logits.astype(np.float64),
                          np.array([row["logits"] for row in cli], dtype=np.float64))
    assert got.labels == [row["label"] for row in cli]
    assert got.model_labels == [row["model_label"] for row in cli]
    if set(keys) == {"C", "E", "N"}:
        # Scored as the CLI's predictions file is.
        assert cohex.eval.report(test_pairs, got) == cohex.eval.report(test_pairs, out)


def test_tokenize_equals_the_cli(run_cli, deberta, fixtures, test_pairs, tmp_path):
    cli = run_cli("tokenize", "--model", fixtures / "deberta-v3-tiny", "--data", test_pairs,
                  "--max-length", 64).stdout
    got = deberta.tokenize(test_pairs, max_length=64)
    assert got == [json.loads(line) for line in cli.splitlines() if line.strip()]


def test_pairs_as_tuples_and_dicts(deberta):
    a = deberta.predict([("the robot dropped the cup", "the cup fell")])
    b = deberta.predict([{"premise": "the robot dropped the cup", "hypothesis": "the cup fell"}])
    assert np.array_equal(a.probs, b.probs)
    assert a.labels[0] in {"C", "E", "N"}
    assert a.to_records()[0]["label"] == a.labels[0]


def test_bad_folder_raises_the_cli_message(run_cli, tmp_path, test_pairs):
    (tmp_path / "m").mkdir()
    r = run_cli("predict", "--model", tmp_path / "m", "--data", test_pairs, check=False)
    assert r.returncode == 2
    with pytest.raises(cohex.UserError) as e:
        cohex.Model(tmp_path / "m")
    assert str(e.value) in r.stderr


def _short_pairs(n):
    return [(f"step {i}: pick up the cup", "the robot dropped the cup") for i in range(n)]


def test_predict_releases_the_gil(deberta):
    ticks = []
    running = threading.Event()
    done = threading.Event()

    def count():
        running.set()
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    running.wait()
    start = time.perf_counter()
    got = deberta.predict(_short_pairs(10000), batch_size=64)
    end = time.perf_counter()
    done.set()
    counter.join()
    assert got.probs.shape[0] == 10000
    during = [t for t in ticks if start < t < end]
    # With the GIL held for the whole call the counter could not tick at all meanwhile; with it
    # released it ticks about once a millisecond (fewer on a loaded machine).
    assert len(during) >= 20, (len(during), end - start)


def test_ctrl_c_interrupts_predict(deberta):
    timer = threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        deberta.predict(_short_pairs(200000), batch_size=32)
    timer.join()
    # Stopped at the next batch (of tokenisation or of forward passes), not at the end of the
    # 200,000 pairs (about 20 s here); the model is usable afterwards.
    assert time.perf_counter() - start < 10
    assert deberta.predict(_short_pairs(3)).probs.shape == (3, 3)
