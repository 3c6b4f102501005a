#!/usr/bin/python3
"""The cost of cohex.Model(...).predict from Python against `cohex predict` on the same pairs.

Each side runs as one process (start-up, loading the model, classifying; the CLI also writes
its JSON Lines), REPS times, alternated; both on `--threads` intra-op threads. Prints, per side,
the best wall time and the best CPU time (user + system of the process: less disturbed than the
wall time by other work on the machine), and the ratios.

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench_python_overhead.py [--model DIR]
        [--pairs N] [--reps R] [--threads T]
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cohex

ROOT = Path(__file__).resolve().parents[1]
PREDICT = """
import sys, cohex
cohex.set_quiet()
model = cohex.Model(sys.argv[1], threads=int(sys.argv[3]))
model.predict(cohex.data.read(sys.argv[2]), batch_size=32, max_length=512)
"""


def timed(cmd, env):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, check=True, env=env)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default=str(ROOT.parent / "shared/fixtures/hf-tiny/deberta-v3-tiny"))
    parser.add_argument("--pairs", type=int, default=10000)
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--cohex", default=str(ROOT / "build" / "cohex"))
    args = parser.parse_args()
    src = cohex.data.split("coexp:RoboFail_generated.json",
                           "coexp:CounterFactual_generated.json")["test"]
    env = {**os.environ, "OMP_WAIT_POLICY": "PASSIVE"}
    with tempfile.TemporaryDirectory() as tmp:
        pairs = os.path.join(tmp, "pairs.jsonl")
        with open(pairs, "w", encoding="utf-8") as f:
            for i in range(args.pairs):
                p = src[i % len(src)]
                f.write(json.dumps({"premise": p["premise"], "hypothesis": p["hypothesis"]}) + "\n")
        script = os.path.join(tmp, "predict.py")
        Path(script).write_text(PREDICT)
        cli_cmd = [args.cohex, "-q", "--threads", str(args.threads), "predict", "--model",
                   args.model, "--data", pairs, "--out", os.path.join(tmp, "out.jsonl")]
        py_cmd = [sys.executable, script, args.model, pairs, str(args.threads)]
        cli, py = [], []
        for _ in range(args.reps):
            cli.append(timed(cli_cmd, env))
            py.append(timed(py_cmd, env))
    print(f"{args.pairs} pairs, {args.model}, {args.threads} thread(s), best of {args.reps}, "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for name, runs in (("cohex predict", cli), ("cohex.Model.predict", py)):
        print(f"{name:20} wall {min(w for w, _ in runs):7.2f} s  cpu {min(c for _, c in runs):7.2f} s"
              f"  (wall: {' '.join(f'{w:.2f}' for w, _ in runs)})")
    print(f"ratio python/cli     wall {min(w for w, _ in py) / min(w for w, _ in cli):.3f}"
          f"  cpu {min(c for _, c in py) / min(c for _, c in cli):.3f}")


if __name__ == "__main__":
    main()
