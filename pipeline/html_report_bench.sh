#!/usr/bin/env bash
# The report page's load time at the size it is meant to open quickly at (a report over 10 systems
# x 3 seeds x 364 pairs opens in under 2 s in Chromium). A speed target is measured here, not asserted in a
# timed unit test: the number depends on the machine and its load, so it is printed with both.
#
#   pipeline/html_report_bench.sh [BUILD_DIR] [WORK_DIR]
#
# Runs the tiny experiment (tests/testdata/experiment-tiny.json, random-weight fixtures, about
# 10 s) once into WORK_DIR, writes a synthetic experiment folder beside it whose results.json
# lists 10 systems x 3 seeds over those runs (30 runs x 364 test pairs = 10 920 error-browser
# rows), builds its page with `cohex report`, and opens it 3 times (COHEX_BENCH_LOADS) in
# headless Chromium. Each load prints the page's own measurement, written into the DOM by its
# script (data-report-ms: performance.now() once the first page of rows is built, i.e. from
# navigation start through parsing the whole file and the first page's DOM), and the wall time
# of the whole `chromium --dump-dom` process (browser start, layout, serialising the DOM and
# shut-down included).
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$src/build}" && pwd)
work=${2:-$(mktemp -d /tmp/cohex-report-bench-XXXXXX)}
mkdir -p "$work"
fixtures=${COHEX_FIXTURES_DIR:-$src/../shared/fixtures/hf-tiny}

if [ ! -f "$work/tiny/results.json" ]; then
  "$build/cohex" --threads 2 experiment "$src/tests/testdata/experiment-tiny.json" \
    --models-dir "$fixtures" --out "$work/tiny" >"$work/experiment.log" 2>&1
fi

# 10 systems x 3 seeds, each run one of the tiny experiment's (absolute paths, so the synthetic
# folder needs no copies).
rm -rf "$work/big"
mkdir -p "$work/big"
python3 - "$work/tiny/results.json" "$work/big/results.json" <<'EOF'
import json, sys
results = json.load(open(sys.argv[1]))
runs = [r for s in results["systems"] if not s.get("skipped") for r in s.get("runs", [])]
template = next(s for s in results["systems"] if not s.get("skipped") and s.get("runs"))
systems = []
for i in range(10):
    s = dict(template)
    s["name"] = "System %d" % i
    s["seeds"] = [0, 1, 2]
    s["runs"] = [runs[(3 * i + k) % len(runs)] for k in range(3)]
    systems.append(s)
results["systems"] = systems
json.dump(results, open(sys.argv[2], "w"), indent=2)
EOF
"$build/cohex" report "$work/big" --out "$work/big.html" >/dev/null 2>&1
rows=$(python3 -c "import json; print(sum(len(s['runs']) for s in json.load(open('$work/big/results.json'))['systems']) * 364)")
echo "page: $work/big.html, $(stat -c %s "$work/big.html") bytes, $rows rows"
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"

for i in $(seq "${COHEX_BENCH_LOADS:-3}"); do
  out="$work/chromium-$i"
  rm -rf "$out"
  mkdir -p "$out"
  start=$(date +%s.%N)
  HOME="$out" timeout 300 chromium --headless --no-sandbox --disable-gpu --no-first-run \
    --disable-extensions --disable-background-networking \
    --host-resolver-rules='MAP * ~NOTFOUND' --user-data-dir="$out/profile" \
    --dump-dom "file://$work/big.html" >"$out/dom.html" 2>"$out/chromium.log"
  end=$(date +%s.%N)
  page_ms=$(grep -o 'data-report-ms="[0-9.]*"' "$out/dom.html" | head -1 | grep -o '[0-9.]*' ||
    echo "?")
  printf 'load %d: page %s ms (script-measured), chromium wall %.1f s, load average %s\n' \
    "$i" "$page_ms" "$(echo "$end - $start" | bc)" "$(cut -d' ' -f1-3 /proc/loadavg)"
done
