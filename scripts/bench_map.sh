#!/usr/bin/env bash
# Map-level benchmark (docs/benchmarks.md, issue 10): renders every strux synth preset (long
# enough walks to visit every room), maps each with --segmenter none and with the simulated
# segmentation (--seg-noise medium), and prints `strux eval map` for both.
#   scripts/bench_map.sh WORK [SEED]        (WORK: a scratch folder; sequences are reused)
set -euo pipefail
work=${1:?usage: bench_map.sh WORK [SEED]}
seed=${2:-3}
strux="$(cd "$(dirname "$0")/.." && pwd)/build/bin/strux"
presets=(room l_room curved glass kitchen apartment doors furnished corridors)
mkdir -p "$work"
for p in "${presets[@]}"; do
  n=900
  case $p in apartment|doors|furnished|corridors) n=1500 ;; esac
  seq="$work/seq/$p-$seed"
  [ -f "$seq/scene.json" ] || "$strux" synth --preset "$p" --seed "$seed" --frames "$n" \
      --seg-noise medium --out "$seq" --quiet
done
for mode in none labels; do
  gts=() preds=()
  for p in "${presets[@]}"; do
    seq="$work/seq/$p-$seed"
    out="$work/map-$mode/$p-$seed"
    seg=(--segmenter none)
    [ "$mode" = labels ] && seg=(--segmenter labels --labels "$seq/label_pred" --confidence "$seq/confidence")
    "$strux" map --dataset "tum:$seq" --out "$out" --no-masks --quiet "${seg[@]}"
    gts+=(--gt "$seq") preds+=(--pred "$out")
  done
  echo "== --segmenter $mode"
  "$strux" eval map "${gts[@]}" "${preds[@]}" --json "$work/eval-map-$mode.json"
done
