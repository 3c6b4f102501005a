#!/usr/bin/env bash
# Makes sure the authors' data (Pramanick & Rossi, IROS 2024; the six files of data/coexp.sha256)
# is where cohex looks for it (core/paths.h): $COHEX_COEXP_DIR, else ROOT/data/coexp/, else
# ROOT/../shared/coexp/. Where none holds it, downloads it into ROOT/data/coexp/ with
# data/fetch.sh (every file sha256-checked). Where that fails too (no network), prints one
# message saying where to put the data and exits 3, so that scripts/bootstrap.sh stops before
# building the tests that need it.
#
#   scripts/find_data.sh          # ROOT is this checkout
#   scripts/find_data.sh ROOT     # another checkout (tests point it at an empty folder)
#
# Prints the data folder on stdout. Environment: COHEX_COEXP_DIR (a folder that must hold the
# data), COHEX_COEXP_URL (data/fetch.sh's download folder).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
root=$(cd "${1:-$here}" && pwd)
mapfile -t files < <(awk '{print $2}' "$here/data/coexp.sha256")

complete() {
  local f
  for f in "${files[@]}"; do [[ -f $1/$f ]] || return 1; done
}

if [[ -n ${COHEX_COEXP_DIR:-} ]]; then
  complete "$COHEX_COEXP_DIR" && { echo "$COHEX_COEXP_DIR"; exit 0; }
  echo "find_data: COHEX_COEXP_DIR=$COHEX_COEXP_DIR does not hold the authors' data" \
    "(${files[*]}); unset it or put the files there" >&2
  exit 3
fi
for dir in "$root/data/coexp" "$root/../shared/coexp"; do
  if complete "$dir"; then
    (cd "$dir" && pwd)
    exit 0
  fi
done

log=$(mktemp "${TMPDIR:-/tmp}/cohex-fetch-log.XXXXXX")
trap 'rm -f "$log"' EXIT
if "$here/data/fetch.sh" "$root/data/coexp" >"$log" 2>&1; then
  echo "find_data: downloaded the authors' data into $root/data/coexp (sha256-checked)" >&2
  echo "$root/data/coexp"
  exit 0
fi
reason=$(grep -v '^fetch.sh: [^ ]*$' "$log" | tail -n 1 || true)
cat >&2 <<EOF
find_data: the authors' data was not found and could not be downloaded (${reason:-data/fetch.sh failed}).
  Put its six files (RoboFail_generated.json, RoboFail_generated_w_SRL.json,
  CounterFactual_generated.json, preprocessed/{train,val,test}.csv of
  github.com/pradippramanick/coexp-iros24, data/) in $root/data/coexp/ or
  $(cd "$root/.." && pwd)/shared/coexp/, or name their folder with COHEX_COEXP_DIR, or run
  data/fetch.sh where github.com is reachable; then run scripts/bootstrap.sh again.
EOF
exit 3
