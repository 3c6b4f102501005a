# Sourced by run_ablation_finetune_start.sh and run_selection_mlm_then_coherence.sh (needs COHEX and SEEDS): the offline
# recipe's fine-tuning (configs/offline/finetune.json, 30 epochs, one thread per run) from INIT
# for every seed of SEEDS, the seeds side by side as the recipe's "jobs": 3 runs them, each into
# PREFIX<seed>; a seed whose metrics.json exists is not run again. Fails if any training fails.
#   finetune_seeds INIT PREFIX
finetune_seeds() {
  _pids=""
  for _seed in $SEEDS; do
    [ -f "$2$_seed/metrics.json" ] || "$COHEX" -q train --config configs/offline/finetune.json \
      --resume --set "model.init=$1" --set "train.epochs=30" \
      --set "train.seed=$_seed" --set "output_dir=$2$_seed" &
    _pids="$_pids $!"
  done
  for _pid in $_pids; do wait "$_pid"; done
}
