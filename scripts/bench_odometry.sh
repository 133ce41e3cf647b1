#!/usr/bin/env bash
# RGB-D odometry peers (docs/benchmarks.md, issue 11): `strux-bench odometry` on the shared real
# 7-Scenes kitchen (500 frames) and on a `strux synth` room, every peer method, pinned to one CPU.
#   scripts/bench_odometry.sh WORK [CPU] [FRAMES]
# WORK: a scratch folder (the synthetic sequence is reused); CPU: the CPU to pin to (default 0);
# FRAMES: --frames of the kitchen run (default all 500). Writes WORK/<sequence>/<method>/
# trajectory.txt, frames.csv and WORK/<sequence>/summary.md, and prints the tables. Needs a tree
# configured with -DSTRUX_BUILD_BENCH=ON in build-bench (or STRUX_BENCH=path/to/strux-bench).
set -euo pipefail
work=${1:?usage: bench_odometry.sh WORK [CPU] [FRAMES]}
cpu=${2:-0}
frames=${3:-}
root="$(cd "$(dirname "$0")/.." && pwd)"
bench=${STRUX_BENCH:-$root/build-bench/bin/strux-bench}
strux=$root/build/bin/strux
[ -x "$strux" ] || strux=$root/build-bench/bin/strux
kitchen=$root/../shared/data/redkitchen-000-499
mkdir -p "$work"

# The 7-Scenes reader looks for frame-NNNNNN.color.png; this copy of the kitchen has .color.jpg.
# Until the reader accepts both, read it through a folder of symlinks (imdecode goes by content).
if [ -d "$kitchen" ] && [ ! -e "$kitchen/frame-000000.color.png" ]; then
  view="$work/redkitchen-000-499-view"
  mkdir -p "$view"
  for f in "$kitchen"/*; do
    b=$(basename "$f")
    case $b in
      *.color.jpg) ln -sf "$f" "$view/${b%.jpg}.png" ;;
      *) ln -sf "$f" "$view/$b" ;;
    esac
  done
  kitchen=$view
fi

range=()
[ -n "$frames" ] && range=(--frames "$frames")
if [ -d "$kitchen" ]; then
  "$bench" odometry --dataset "7scenes:$kitchen" --cpu "$cpu" --out "$work/redkitchen" "${range[@]}"
else
  echo "bench_odometry.sh: $kitchen not found, skipping the real sequence" >&2
fi

synth="$work/synth-room"
[ -f "$synth/groundtruth.txt" ] || "$strux" synth --preset room --frames 60 --out "$synth"
"$bench" odometry --dataset "tum:$synth" --cpu "$cpu" --out "$work/synth-room"
