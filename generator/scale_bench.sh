#!/usr/bin/env bash
# The generator at scale: wall time, peak memory and time per triplet of
# `cohex datagen` for 10^3 ... 10^6 triplets, for the paper's four tasks
# (configs/datagen/paper-cf-scale.json, up to 10^5) and for every task type
# (configs/datagen/all-tasks-scale.json, up to 10^6). Prints the README's table rows with the
# machine, its load, the date and the commit. Not a test: it takes about 20 minutes.
#
#   generator/scale_bench.sh                 # both configs, every size
#   COHEX=build/cohex WORKERS=2 OUT=/tmp/scale generator/scale_bench.sh
#   SIZES_PAPER="1000 10000" SIZES_ALL="1000 10000" generator/scale_bench.sh   # a quick look
set -euo pipefail
cd "$(dirname "$0")/.."
cohex=${COHEX:-build/cohex}
workers=${WORKERS:-1}
out=${OUT:-$(mktemp -d)}
sizes_paper=${SIZES_PAPER:-"1000 10000 100000"}
sizes_all=${SIZES_ALL:-"1000 10000 100000 1000000"}
mkdir -p "$out"

echo "# $(date -u +%F) commit $(git rev-parse --short HEAD), $(nproc) cores," \
  "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), workers $workers"
echo "# load before: $(uptime | sed 's/.*load average: //')"
echo "| config | N | wall (s) | peak RSS (MB) | µs per triplet | file (MB) | load (1 min) |"
echo "|---|---:|---:|---:|---:|---:|---:|"
run() {
  local config=$1 n=$2
  local name
  name=$(basename "$config" .json)
  local file=$out/$name-$n.jsonl
  /usr/bin/time -v "$cohex" --quiet datagen --config "$config" --count "$n" --workers "$workers" \
    --out "$file" 2>"$out/$name-$n.time" >/dev/null
  local wall rss lines
  wall=$(grep 'Elapsed (wall clock)' "$out/$name-$n.time" | awk '{print $NF}' |
    awk -F: '{ if (NF == 3) print $1 * 3600 + $2 * 60 + $3; else print $1 * 60 + $2 }')
  rss=$(grep 'Maximum resident set size' "$out/$name-$n.time" | awk '{print int($NF / 1024)}')
  lines=$(wc -l <"$file")
  if [[ $lines -ne $n ]]; then
    echo "scale_bench: $file has $lines records, not $n" >&2
    exit 1
  fi
  local load
  load=$(cut -d' ' -f1 /proc/loadavg)
  printf '| %s | %d | %.1f | %d | %.0f | %d | %s |\n' "$name" "$n" "$wall" "$rss" \
    "$(echo "$wall * 1000000 / $n" | bc -l)" "$(($(stat -c %s "$file") / 1000000))" "$load"
  rm -f "$file"
}
for n in $sizes_paper; do run configs/datagen/paper-cf-scale.json "$n"; done
for n in $sizes_all; do run configs/datagen/all-tasks-scale.json "$n"; done
echo "# load after: $(uptime | sed 's/.*load average: //')"
