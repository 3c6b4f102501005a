#!/usr/bin/env bash
# Downloads the authors' data (Pramanick & Rossi, IROS 2024) into data/coexp/ from the pinned
# commit of github.com/pradippramanick/coexp-iros24 and checks every file's sha256 against
# data/coexp.sha256. The data is not redistributed with cohex: its repository has no license.
#
#   data/fetch.sh            # into data/coexp/
#   data/fetch.sh DIR        # into DIR (then export COHEX_COEXP_DIR=DIR)
#
# Environment: COHEX_COEXP_URL, the folder the six files are downloaded from (default: the
# pinned commit's data/ on raw.githubusercontent.com; a mirror must hold the same bytes, since
# every file is checked against data/coexp.sha256 before anything is installed).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dest=${1:-$here/coexp}
commit=33f2490fc3239da0a438a9c0bec3bccf48300193
base=${COHEX_COEXP_URL:-https://raw.githubusercontent.com/pradippramanick/coexp-iros24/$commit/data}
files=(RoboFail_generated_w_SRL.json RoboFail_generated.json CounterFactual_generated.json
       preprocessed/train.csv preprocessed/val.csv preprocessed/test.csv)

if command -v curl >/dev/null; then
  get() { curl -fsSL --connect-timeout 20 --retry 3 -o "$2" "$1"; }
elif command -v wget >/dev/null; then
  get() { wget -q --connect-timeout=20 --tries=3 -O "$2" "$1"; }
else
  echo "fetch.sh: need curl or wget" >&2; exit 1
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/cohex-fetch.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/preprocessed"
for f in "${files[@]}"; do
  echo "fetch.sh: $f" >&2
  get "$base/$f" "$tmp/$f"
done
(cd "$tmp" && sha256sum --quiet -c "$here/coexp.sha256") || {
  echo "fetch.sh: checksum mismatch; nothing was installed" >&2; exit 1; }
mkdir -p "$dest/preprocessed"
for f in "${files[@]}"; do mv "$tmp/$f" "$dest/$f"; done
cp "$here/coexp.sha256" "$dest/SHA256SUMS"
echo "fetch.sh: data in $dest" >&2
