#!/usr/bin/env bash
# The seven dataset ablations without downloaded weights. Every row starts from the
# offline recipe's coherence-stage checkpoint and is fine-tuned with the recipe's settings
# (configs/ablations/offline/*.json), three seeds; results land in
# experiments/ablation-<name>-offline/ (results.md, results.json, run_info.json; the runs/
# folder with the weights is not committed).
#
#   build/cohex recipe configs/offline/recipe.json      # once: the init (and the Ours runs)
#   experiments/run_offline_ablations.sh                # all seven, cheapest first
#   experiments/run_offline_ablations.sh no-robofail    # one
#
# The "Ours (offline)" row is the same training in every ablation, and the same as the
# recipe's own fine-tuning (the same init, config, overrides and seeds), so its finished runs
# are linked in from the recipe, or from the first ablation that trained them, instead of being
# trained seven times; the experiment reuses a finished run and evaluates it again.
# Environment: COHEX (default build/cohex), RECIPE (default experiments/offline/runs/recipe),
# ROWS_ONLY=1 (train the ablation's own rows, not Ours, and write no final results: for a
# second core; run again without it for the results).
# OPENBLAS_CORETYPE=Haswell, as the committed runs had it: OpenBLAS otherwise picks kernels
# by CPU, and the weights (so the numbers) differ in the last bits from machine to machine.
set -euo pipefail
cd "$(dirname "$0")/.."
export OPENBLAS_CORETYPE=${OPENBLAS_CORETYPE:-Haswell}
cohex=${COHEX:-build/cohex}
recipe=${RECIPE:-experiments/offline/runs/recipe}
init=$recipe/coherence/best
if [[ ! -f $init/config.json ]]; then
  echo "run_offline_ablations: no coherence checkpoint at $init;" \
    "run: $cohex recipe configs/offline/recipe.json" >&2
  exit 2
fi
# The seven, cheapest first.
all=(no-counterfactual data-size per-family no-robofail label-smoothing generated-vs-authors-cf
  bf16)
names=("$@")
((${#names[@]})) || names=("${all[@]}")
# Where finished "Ours (offline)" runs may already be.
sources=("$recipe/finetune/runs/offline-recipe")
for n in "${all[@]}"; do sources+=("experiments/ablation-$n-offline/runs/ours-offline"); done
for name in "${names[@]}"; do
  config=configs/ablations/offline/$name.json
  [[ -f $config ]] || { echo "run_offline_ablations: no $config" >&2; exit 2; }
  out=experiments/ablation-$name-offline
  for seed in 0 1 2; do
    dst=$out/runs/ours-offline/seed-$seed
    [[ -f $dst/train/metrics.json ]] && continue
    for src in "${sources[@]}"; do
      if [[ -f $src/seed-$seed/train/metrics.json && -f $src/seed-$seed/train/best/config.json ]]; then
        mkdir -p "$dst"
        rm -rf "$dst/train"
        cp -al "$src/seed-$seed/train" "$dst/train"
        [[ -f $src/seed-$seed/timing.json ]] && cp "$src/seed-$seed/timing.json" "$dst/"
        echo "run_offline_ablations: $name: Ours (offline) seed $seed from $src" >&2
        break
      fi
    done
  done
  # The linking above may have made the folder; cohex takes a folder without its marker only
  # with --force, which is safe here only while it holds nothing but those linked runs.
  force=()
  if [[ ! -f $out/.cohex-output ]] &&
    [[ -z $(find "$out" -mindepth 1 -not -path "$out/runs" -not -path "$out/runs/ours-offline" \
      -not -path "$out/runs/ours-offline/*" -print -quit) ]]; then
    force=(--force)
  fi
  start=$(date +%s)
  if [[ ${ROWS_ONLY:-0} == 1 ]]; then
    # The ablation's own rows only (e.g. on a second core while the first trains Ours): a
    # copy of the config without ours.json, beside it so that its paths resolve the same.
    # A later full run reuses these runs and writes the results.
    rows=$(mktemp -p configs/ablations/offline ".rows-$name-XXXX.json")
    trap 'rm -f "$rows"' EXIT
    python3 -c 'import json, sys
d = json.load(open(sys.argv[1]))
d["systems"] = [s for s in d["systems"] if s != "ours.json"]
json.dump(d, open(sys.argv[2], "w"), indent=1)' "$config" "$rows"
    "$cohex" experiment "$rows" --init "$init" --out "$out" "${force[@]}"
    rm -f "$rows"
  else
    "$cohex" experiment "$config" --init "$init" "${force[@]}"
  fi
  echo "run_offline_ablations: $name took $(($(date +%s) - start)) s" >&2
done
