# Sourced by scripts/chaos_train.sh and scripts/determinism.sh: the one tiny training run both
# use. Sets `cohex` and `work`, and writes into $work a train config ($work/train.json) for the
# deberta-v3-tiny fixture on the first 48 training and 12 validation pairs of the authors'
# split, 3 epochs of 6 steps (batch 8), an evaluation and a checkpoint every 2 steps (the newest
# two kept), one thread. $1 names the caller in messages; run from the repository root.
# Environment: COHEX (default build/cohex), COHEX_COEXP_DIR (else data/coexp, ../shared/coexp),
# COHEX_FIXTURES_DIR (default ../shared/fixtures/hf-tiny), WORK (default a fresh /tmp folder).
tiny_train_setup() {
  local who=$1 coexp=${COHEX_COEXP_DIR:-} fixture d
  cohex=$(realpath "${COHEX:-build/cohex}")
  for d in data/coexp ../shared/coexp; do [[ -z $coexp && -d $d ]] && coexp=$d; done
  if [[ ! -f $coexp/preprocessed/train.csv ]]; then
    echo "$who: the authors' split was not found (COHEX_COEXP_DIR, data/coexp, ../shared/coexp)" >&2
    exit 2
  fi
  fixture=$(realpath "${COHEX_FIXTURES_DIR:-../shared/fixtures/hf-tiny}")/deberta-v3-tiny
  [[ -f $fixture/config.json ]] || { echo "$who: no fixture at $fixture" >&2; exit 2; }
  work=${WORK:-$(mktemp -d "/tmp/cohex-$who-XXXXXX")}
  mkdir -p "$work"
  head -n 49 "$coexp/preprocessed/train.csv" > "$work/train.csv"
  head -n 13 "$coexp/preprocessed/val.csv" > "$work/val.csv"
  cat > "$work/train.json" <<JSON
{"model": {"init": "$fixture", "max_length": 64},
 "data": {"train": "$work/train.csv", "val": "$work/val.csv", "test": ""},
 "train": {"epochs": 3, "batch_size": 8, "threads": 1, "eval_every": 2, "keep_checkpoints": 2},
 "output_dir": "$work/unused"}
JSON
}
