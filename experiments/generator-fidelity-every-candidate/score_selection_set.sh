#!/bin/sh
# The generator-fidelity selection, rounds 7-8: scores every generated-row run of an experiment folder on train.csv's
# CounterFactual pairs (first of each repeated pair kept; no generated row trains on them) and
# prints each system's three-seed macro-F1. Usage:
#   score_selection_set.sh EXPERIMENT_DIR [COHEX]     (COHEX: default build/cohex)
# Writes EXPERIMENT_DIR/selection-set/ (the pairs, one eval folder per run, scores.md).
set -eu
exp=$1
cohex=${2:-build/cohex}
coexp=${COHEX_COEXP_DIR:-}
[ -n "$coexp" ] || for d in data/coexp ../shared/coexp; do [ -d "$d" ] && coexp=$d && break; done
out=$exp/selection-set
mkdir -p "$out"
python3 - "$coexp/preprocessed/train.csv" "$out/train-cf.tsv" <<'PY'
import csv, os, sys
csv.field_size_limit(10**8)
src, dst = sys.argv[1], sys.argv[2]
with open(src, newline="") as f:
    reader = csv.DictReader(f, delimiter="\t")
    rows, seen = [], set()
    for r in reader:
        if "autogen" in r["task_id"] and (r["premise"], r["hypothesis"]) not in seen:
            seen.add((r["premise"], r["hypothesis"]))
            rows.append(r)
with open(dst + ".tmp", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=reader.fieldnames, delimiter="\t", lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
os.replace(dst + ".tmp", dst)
print(f"{dst}: {len(rows)} pairs", file=sys.stderr)
PY
for run in "$exp"/runs/*/seed-*; do
  sys=$(basename "$(dirname "$run")")
  case $sys in *authors-counterfactual*) continue ;; esac  # trains on these pairs
  dir=$out/$sys-$(basename "$run")
  [ -f "$dir/report.json" ] && continue
  "$cohex" -q --threads 1 eval --model "$run/train/best" --data "$out/train-cf.tsv" \
    --max-length 256 --out "$dir" --allow-seen-unseen --unseen-task-types "" >/dev/null
done
python3 - "$exp" "$out" <<'PY' | tee "$out/scores.md"
import glob, json, os, statistics, sys
exp, out = sys.argv[1], sys.argv[2]
print("| system | selection set macro-F1, mean ± sd | per seed | validation macro-F1, mean ± sd |")
print("|---|---|---|---|")
for sysdir in sorted(glob.glob(os.path.join(exp, "runs", "*"))):
    sys_ = os.path.basename(sysdir)
    seeds = sorted(glob.glob(os.path.join(sysdir, "seed-*")))
    val = [json.load(open(os.path.join(s, "train", "metrics.json")))["best"]["val"]["macro_f1"]
           for s in seeds]
    sel = [json.load(open(os.path.join(out, sys_ + "-" + os.path.basename(s), "report.json")))
           ["subsets"]["all"]["macro_f1"] for s in seeds
           if os.path.exists(os.path.join(out, sys_ + "-" + os.path.basename(s), "report.json"))]
    def ms(v):
        return "%.3f ± %.3f" % (statistics.mean(v), statistics.stdev(v)) if len(v) > 1 else "-"
    print("| %s | %s | %s | %s |" % (sys_, ms(sel), " / ".join("%.3f" % x for x in sel), ms(val)))
PY
