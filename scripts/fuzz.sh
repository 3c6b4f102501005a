#!/usr/bin/env bash
# Builds the fuzz targets (fuzz/*_fuzz.cpp) with clang-14 under libFuzzer,
# AddressSanitizer and UndefinedBehaviorSanitizer into their own build folder (build-fuzz/,
# never build/), then runs them one after the other.
#
#   scripts/fuzz.sh                     # every target, 60 s each
#   scripts/fuzz.sh safetensors 1800    # one target, up to 30 minutes
#   scripts/fuzz.sh all 300             # every target, up to 5 minutes each
#   scripts/fuzz.sh safetensors 0       # build only
#
# A run stops after COHEX_FUZZ_RUNS executions (1000000) or SECONDS, whichever comes first. It
# fuzzes a working corpus, build-fuzz/corpus/<target>, seeded from fuzz/corpus/<target> and
# fuzz/regressions/<target>; what it finds stays there (copy an input into fuzz/corpus/ by hand
# when it is worth replaying in ctest). A crash, leak, timeout (10 s) or sanitizer report saves
# its input in build-fuzz/crashes/<target>/: fix the reader, then copy the input to
# fuzz/regressions/<target>/ so that ctest replays it. Each run appends a line (date, target,
# executions, seconds, corpus files, result) to build-fuzz/fuzz-results.tsv; the exit status is
# non-zero if any target crashed.
#
# Environment: COHEX_FUZZ_BUILD_DIR (build-fuzz), COHEX_FUZZ_JOBS (build jobs, nproc),
# COHEX_FUZZ_RUNS, COHEX_FUZZ_ARGS (more libFuzzer flags, e.g. -jobs=2), COHEX_FUZZ_BUILD=0 (run
# what is built, without building).
set -euo pipefail
cd "$(dirname "$0")/.."

target=${1:-all}
seconds=${2:-60}
build=${COHEX_FUZZ_BUILD_DIR:-build-fuzz}
runs=${COHEX_FUZZ_RUNS:-1000000}
jobs=${COHEX_FUZZ_JOBS:-$(nproc)}

for tool in clang++-14 cmake ninja; do
  if ! command -v "$tool" >/dev/null; then
    echo "fuzz.sh: $tool not found (Debian: apt-get install clang-14 libclang-rt-14-dev" \
      "cmake ninja-build)" >&2
    exit 2
  fi
done
if [[ $build == build || $build == build/ ]]; then
  echo "fuzz.sh: refusing to build into build/ (the instrumented build needs its own folder)" >&2
  exit 2
fi

targets=()
for src in fuzz/*_fuzz.cpp; do
  name=$(basename "$src" _fuzz.cpp)
  [[ $target == all || $target == "$name" ]] && targets+=("$name")
done
if ((${#targets[@]} == 0)); then
  echo "fuzz.sh: no target $target (the targets: $(ls fuzz/*_fuzz.cpp | xargs -n1 basename |
    sed 's/_fuzz.cpp//' | tr '\n' ' '))" >&2
  exit 2
fi

# Its own build type (no CMake flags), so that COHEX_FUZZ's -O1 -g are the only ones.
if [[ ! -f $build/CMakeCache.txt ]]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=Fuzz \
    -DCOHEX_FUZZ=ON >/dev/null
fi
if [[ ${COHEX_FUZZ_BUILD:-1} != 0 ]]; then
  cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}"
fi
((seconds > 0)) || exit 0

# LibTorch's thread pools would only add noise (and threads) to each execution.
export OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
results=$build/fuzz-results.tsv
[[ -f $results ]] || printf 'date\ttarget\texecutions\tseconds\tcorpus_files\tresult\n' >"$results"
status=0
for name in "${targets[@]}"; do
  corpus=$build/corpus/$name
  crashes=$build/crashes/$name
  mkdir -p "$corpus" "$crashes"
  for seeds in fuzz/corpus/$name fuzz/regressions/$name; do
    [[ -d $seeds ]] && cp -n "$seeds"/* "$corpus"/ 2>/dev/null || true
  done
  dict=()
  [[ -f fuzz/dict/$name.dict ]] && dict=(-dict="fuzz/dict/$name.dict")
  log=$build/fuzz-$name.log
  echo "fuzz.sh: $name: up to $runs executions or $seconds s (log: $log)" >&2
  start=$(date +%s)
  rc=0
  # shellcheck disable=SC2086
  nice -n 19 "$build/fuzz/fuzz_$name" "$corpus" "${dict[@]}" -runs="$runs" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
    -artifact_prefix="$crashes/" ${COHEX_FUZZ_ARGS:-} >"$log" 2>&1 || rc=$?
  elapsed=$(($(date +%s) - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  files=$(find "$corpus" -type f | wc -l)
  result=ok
  if ((rc != 0)); then
    result="crash (exit $rc; input in $crashes)"
    status=1
    grep -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error)' "$log" | head -5 >&2 || true
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$(date -u +%FT%TZ)" "$name" "${execs:-?}" "$elapsed" \
    "$files" "$result" | tee -a "$results"
done
exit $status
