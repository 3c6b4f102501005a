#!/usr/bin/env bash
# The cost of cohex.Model(...).predict from Python against `cohex predict` on the same pairs:
# each side as one process (start-up, loading the model, classifying, and for the CLI writing
# its JSON Lines), best of REPS runs, alternated. Prints both times, the ratio, and the time of
# the Python predict call alone. Needs bc.
#
#   python/bench_overhead.sh [MODEL] [PAIRS] [REPS]
#   (defaults: the tiny DeBERTa-v3 fixture, the authors' test.csv repeated to 5000 pairs, 5)
set -euo pipefail
cd "$(dirname "$0")/.."
model=${1:-../shared/fixtures/hf-tiny/deberta-v3-tiny}
pairs=${2:-5000}
reps=${3:-5}
build=${COHEX_BUILD_DIR:-build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_WAIT_POLICY=PASSIVE PYTHONPATH=$build/python
/usr/bin/python3 - "$pairs" "$work/pairs.jsonl" <<'PY'
import json, sys, cohex
src = cohex.data.read(next(p for p in ("data/coexp/preprocessed/test.csv",
                                      "../shared/coexp/preprocessed/test.csv")
                           if __import__("os").path.exists(p)))
n = int(sys.argv[1])
with open(sys.argv[2], "w") as f:
    for i in range(n):
        p = src[i % len(src)]
        f.write(json.dumps({"premise": p["premise"], "hypothesis": p["hypothesis"]}) + "\n")
PY
cat > "$work/predict.py" <<'PY'
import sys, time, cohex
cohex.set_quiet()
model = cohex.Model(sys.argv[1])
pairs = cohex.data.read(sys.argv[2])
start = time.perf_counter()
model.predict(pairs, batch_size=32, max_length=512)
print(f"{time.perf_counter() - start:.3f}", file=sys.stderr)
PY
best() { sort -n | head -1; }
cli=() py=()
for ((i = 0; i < reps; i++)); do
  s=$(date +%s.%N); "$build/cohex" -q predict --model "$model" --data "$work/pairs.jsonl" \
    --out "$work/out.jsonl"; e=$(date +%s.%N); cli+=("$(echo "$e - $s" | bc)")
  s=$(date +%s.%N); /usr/bin/python3 "$work/predict.py" "$model" "$work/pairs.jsonl" \
    2>>"$work/inner"; e=$(date +%s.%N); py+=("$(echo "$e - $s" | bc)")
done
c=$(printf '%s\n' "${cli[@]}" | best)
p=$(printf '%s\n' "${py[@]}" | best)
echo "pairs $pairs, model $model, best of $reps, $(nproc) cores"
echo "cohex predict        ${c} s   (all: ${cli[*]})"
echo "cohex.Model.predict  ${p} s   (all: ${py[*]})"
echo "ratio python/cli     $(echo "scale=4; $p / $c" | bc)"
echo "of which the predict call alone: $(sort -n "$work/inner" | head -1) s (all: $(tr '\n' ' ' <"$work/inner"))"
