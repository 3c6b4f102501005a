#!/usr/bin/env bash
# The inference comparison with the authors' stack over a split, on this machine, now: the Hugging Face reference
# (scripts/hf_reference.py infer) one pair at a time padded to the dataset's longest pair, as the
# authors' script predicts, and length-sorted batches; then `cohex bench --infer-data` (the same
# two policies and one pair at a time unpadded) at the same threads; prints both JSON lines and
# the times relative to the authors' way.
#
#   scripts/infer_compare.sh --tokenizer DIR [--split TEST.tsv] [--also TRAIN.tsv ...]
#                            [--arch deberta-v3-base] [--batch 32]
#
# --also names further splits whose longest pair sets the global padding (the authors padded to
# the whole dataset's longest). Random weights; DIR is any Hugging Face folder whose tokenizer
# cohex loads. Needs Debian's python3-torch and a built build/cohex. DeBERTa-v3-base over the
# paper's test.csv takes about 20 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
coexp=${COHEX_COEXP_DIR:-../shared/coexp}
split=$coexp/preprocessed/test.csv arch=deberta-v3-base batch=32 tokenizer=
also=()
while (($#)); do
  case $1 in
    --tokenizer) tokenizer=$2; shift 2 ;;
    --split) split=$2; shift 2 ;;
    --also) also+=("$2"); shift 2 ;;
    --arch) arch=$2; shift 2 ;;
    --batch) batch=$2; shift 2 ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "infer_compare: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
cohex=${COHEX:-build/cohex}
python=/usr/bin/python3  # Debian's interpreter, where python3-torch lives
[[ -n $tokenizer ]] || { echo "infer_compare: --tokenizer DIR is needed" >&2; exit 2; }
[[ -f $split ]] || { echo "infer_compare: split $split not found (see data/fetch.sh)" >&2; exit 2; }
if ! "$python" -c 'import torch' 2>/dev/null; then
  echo "infer_compare: $python cannot import torch; install Debian's python3-torch" >&2
  exit 2
fi
[[ -x $cohex ]] || { echo "infer_compare: $cohex not found; run scripts/bootstrap.sh" >&2; exit 2; }
threads=$(nproc)
ref_also=() cohex_also=()
for f in "${also[@]}"; do ref_also+=(--length-of "$f"); done
# cohex bench takes the global length from --data as well; pass the longest explicitly instead so
# that no training epoch runs.
longest_pair() {  # tokens of the longest pair of a split, as `cohex tokenize` encodes it
  "$cohex" -q tokenize --model "$tokenizer" --data "$1" |
    "$python" -c 'import json,sys; print(max(len(json.loads(l)["input_ids"]) for l in sys.stdin))'
}
longest=$(longest_pair "$split")
for f in "${also[@]}"; do
  n=$(longest_pair "$f")
  if ((n > longest)); then longest=$n; fi
done
echo "== reference (PyTorch, $threads threads), global padding to $longest tokens" >&2
ref=$("$python" scripts/hf_reference.py infer "$split" --tokenizer "$tokenizer" "${ref_also[@]}" \
  --arch "$arch" --batch "$batch" --threads "$threads" --cohex "$cohex")
echo "== cohex" >&2
ours=$("$cohex" --threads "$threads" bench --arch "$arch" --tokenizer "$tokenizer" \
  --infer-data "$split" --global-length "$longest" --infer-batch "$batch" --json)
printf '%s\n%s\n' "$ref" "$ours"
"$python" - "$ref" "$ours" <<'PY'
import json, sys
ref, ours = (json.loads(a) for a in sys.argv[1:])
rows = [("reference", p["policy"], p["seconds"]) for p in ref["policies"]]
rows += [("cohex", p["policy"], p["seconds"]) for p in ours["infer"]["policies"]]
authors = next(s for who, pol, s in rows if who == "reference" and pol == "one-at-a-time-global")
print(f"\ninference over {ref['file']} ({ref['rows']} pairs, global padding {ref['global_length']} tokens)")
print(f"{'':12}{'policy':24}{'seconds':>10}{'the authors way / this':>24}")
for who, pol, s in rows:
    print(f"{who:12}{pol:24}{s:10.2f}{authors / s:23.2f}x")
PY
