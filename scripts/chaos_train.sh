#!/usr/bin/env bash
# Chaos training. Trains once without interruption, then trains the same run
# again, SIGKILLing it KILLS times and resuming after each kill with --resume; after every kill,
# every checkpoint on disk must load (cohex export reads it strictly), and at the end the final
# and best weights must be byte-identical to the uninterrupted run's.
#
#   scripts/chaos_train.sh [KILLS] [SEED]      (defaults 20 and 1)
#
# The kills alternate between two kinds: at a random moment of the run (a timer, anywhere in a
# step, an evaluation or a write), and just before a random file-system operation of the
# writers (COHEX_FAULT_INJECT=<n>:KILL, so inside a checkpoint write as often as not). The run
# is a tiny DeBERTa-v3 (../shared/fixtures/hf-tiny/deberta-v3-tiny) on the first 48 training
# pairs of the authors' split, 3 epochs of 6 steps, a checkpoint every 2 steps (the newest two
# kept), one thread.
# Environment: COHEX (default build/cohex), COHEX_COEXP_DIR / data/coexp / ../shared/coexp,
# COHEX_FIXTURES_DIR (default ../shared/fixtures/hf-tiny),
# WORK (default a fresh folder under /tmp, kept for inspection). Exit 0 when every check held.
set -euo pipefail
cd "$(dirname "$0")/.."
kills=${1:-20}
seed=${2:-1}
export OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-Haswell}
source scripts/tiny_train.sh
tiny_train_setup chaos_train
train() { "$cohex" -q train --config "$work/train.json" --set "output_dir=$1" "${@:2}"; }

RANDOM=$seed
rm -rf "$work/reference" "$work/chaos"
start=$(date +%s%N)
COHEX_FAULT_INJECT=0 train "$work/reference" 2> "$work/reference.log"
ref_ms=$((($(date +%s%N) - start) / 1000000))
points=$(grep -c "fault point" "$work/reference.log")
echo "chaos_train: uninterrupted run: ${ref_ms} ms, $points write operations ($work/reference)"

done_kills=0 unloadable=0 checked=0 resumes=0 restarts=0 finished=0
log=$work/chaos.log
: > "$log"
while ((!finished)); do
  args=()
  ((resumes)) && args=(--resume)
  if ((done_kills >= kills)); then
    train "$work/chaos" "${args[@]}" >> "$log" 2>&1
    finished=1
    break
  fi
  if ((done_kills % 2 == 0)); then
    # A timer: anywhere from the start to the end of an uninterrupted run.
    delay_ms=$((RANDOM * 32768 + RANDOM))
    delay_ms=$((delay_ms % (ref_ms > 1 ? ref_ms : 1)))
    kind="after ${delay_ms} ms"
    # exec: the background job is cohex itself, so that the kill reaches it.
    (exec "$cohex" -q train --config "$work/train.json" --set "output_dir=$work/chaos" \
      "${args[@]}" >> "$log" 2>&1) &
    pid=$!
    sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
    kill -KILL "$pid" 2> /dev/null || true
    status=0
    { wait "$pid"; } 2> /dev/null || status=$?
  else
    # A resumed run has fewer operations than a whole one: aim within its first two thirds.
    point=$((RANDOM % (points * 2 / 3) + 1))
    kind="at write operation $point"
    status=0
    COHEX_FAULT_INJECT=$point:KILL train "$work/chaos" "${args[@]}" >> "$log" 2>&1 || status=$?
  fi
  resumes=$((resumes + 1))
  if ((status == 0)); then
    # It finished before the kill came: the remaining kills go to runs that are not done yet,
    # so start over from nothing (the check at the end still compares the finished run).
    echo "chaos_train: kill $((done_kills + 1)) ($kind): the run finished first; starting again"
    cmp -s "$work/chaos/final/model.safetensors" "$work/reference/final/model.safetensors" || {
      echo "chaos_train: FAIL: a finished run's final weights differ" >&2
      exit 1
    }
    rm -rf "$work/chaos"
    resumes=0
    restarts=$((restarts + 1))
    continue
  fi
  if ((status != 137)); then
    echo "chaos_train: FAIL: kill $((done_kills + 1)) ($kind): exit status $status, not a kill;" \
      "the run's output is in $log" >&2
    tail -n 5 "$log" >&2
    exit 1
  fi
  done_kills=$((done_kills + 1))
  ckpts=()
  if [[ -d $work/chaos ]]; then
    while IFS= read -r -d '' c; do ckpts+=("$c"); done < <(find "$work/chaos" -mindepth 1 \
      -maxdepth 1 -type d \( -name 'checkpoint-*' -o -name best -o -name final \) \
      -not -name '*.tmp-*' -print0)
  fi
  bad=0
  for c in "${ckpts[@]}"; do
    checked=$((checked + 1))
    if ! "$cohex" -q export --checkpoint "$c" --out "$work/loaded" --force > /dev/null 2>&1; then
      bad=$((bad + 1))
      echo "chaos_train: FAIL: $c does not load after kill $done_kills" >&2
    fi
  done
  unloadable=$((unloadable + bad))
  echo "chaos_train: kill $done_kills ($kind, exit status $status):" \
    "${#ckpts[@]} checkpoint folder(s) on disk, $bad unloadable"
done
same=yes
for f in final/model.safetensors best/model.safetensors; do
  cmp -s "$work/chaos/$f" "$work/reference/$f" || same=no
done
echo "chaos_train: $done_kills kills, $restarts restart(s) of a run that finished first," \
  "$checked checkpoint loads, $unloadable unloadable; final and best weights identical to the" \
  "uninterrupted run: $same"
[[ $same == yes && $unloadable == 0 ]]
