#!/usr/bin/env bash
# Resolution benchmark (issue 8): the same synthetic apartment walk (same scene, trajectory,
# seed and horizontal field of view) rendered at several image sizes, `strux detect --sync` on
# each (planes only with --segmenter none, and the whole pipeline with the simulated labels), and
# one Markdown table: planes and components per frame, median ms per frame, and frame-level
# precision / recall / F1 from `strux eval frames` against the ground truth.
#
# Usage: scripts/bench_resolution.sh [OUT_DIR]          (default /tmp/strux_bench_resolution)
# Environment:
#   STRUX=path         strux binary (default build/bin/strux, relative to the repository root)
#   PRESET=apartment   strux synth preset;  FRAMES=150 frames;  SEED=1
#   RESOLUTIONS="640x480 848x480 1280x720 1280x960"
#   SEGMENTERS="none labels"
#   DEPTH_BIAS=none    strux synth --depth-bias (none, kinect, strong)
#   TASKSET="taskset -c 1"   prefix for the detect runs (pin them to one core; default none)
#   KEEP=1             keep the rendered sequences (default: removed after each resolution)
#
# Camera: square pixels and the same horizontal field of view at every size,
# hfov = 2 atan(320 / 525) = 62.73 deg (the 640x480, f = 525 default), so f = 525 * W / 640 and
# the principal point is the image centre. 848x480 and 1280x720 therefore see a smaller vertical
# field of view (38.1 and 37.8 deg instead of 49.1 deg at 4:3): they see less of the floor and
# ceiling, so their counts are not expected to match 4:3 exactly.
# Timing: `time_ms` of planes.jsonl (the estimator, from the decoded depth image to the planes)
# and of components.jsonl (the pipeline without the segmenter backend), medians over the frames.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
STRUX="${STRUX:-$ROOT/build/bin/strux}"
OUT="${1:-/tmp/strux_bench_resolution}"
PRESET="${PRESET:-apartment}"
FRAMES="${FRAMES:-150}"
SEED="${SEED:-1}"
RESOLUTIONS="${RESOLUTIONS:-640x480 848x480 1280x720 1280x960}"
SEGMENTERS="${SEGMENTERS:-none labels}"
DEPTH_BIAS="${DEPTH_BIAS:-none}"
TASKSET="${TASKSET:-}"
KEEP="${KEEP:-0}"

if [[ ! -x "$STRUX" ]]; then
  echo "bench_resolution.sh: $STRUX is not an executable (set STRUX=path)" >&2
  exit 1
fi
command -v python3 >/dev/null || { echo "bench_resolution.sh: needs python3" >&2; exit 1; }
HFOV="$(python3 -c 'import math; print("%.10f" % (2 * math.degrees(math.atan(320 / 525))))')"
mkdir -p "$OUT"

# Prints one table row from a run's planes.jsonl, components.jsonl and eval frames JSON.
row() {  # res segmenter pred_dir eval_json base_ms
  python3 - "$@" <<'EOF'
import json, math, statistics, sys
res, seg, pred, ev, base = sys.argv[1:6]
def lines(p):
    try:
        with open(p) as f:
            return [json.loads(l) for l in f if l.strip()]
    except FileNotFoundError:
        return []
planes = lines(pred + "/planes.jsonl")
comps = lines(pred + "/components.jsonl")
w, h = map(int, res.split("x"))
f = 0.5 * w / math.tan(math.radians(float(sys.argv[6])) / 2)
vfov = 2 * math.degrees(math.atan(h / 2 / f))
ppf = statistics.mean(len(r["planes"]) for r in planes)
ms = statistics.median(r["time_ms"] for r in planes)
cpf = statistics.mean(len(r["components"]) for r in comps) if comps else float("nan")
pms = statistics.median(r["time_ms"] for r in comps) if comps else float("nan")
p = r_ = f1 = float("nan")
try:
    with open(ev) as fh:
        t = json.load(fh)["total"]
    p, r_, f1 = t["precision"], t["recall"], t["f1"]
except (FileNotFoundError, KeyError):
    pass
base = float(base) if base else ms
fmt = lambda x, d: "–" if x != x else f"{x:.{d}f}"
print(f"| {res} | {vfov:.1f} | {seg} | {len(planes)} | {fmt(ppf, 1)} | {fmt(cpf, 1)} | "
      f"{fmt(ms, 2)} | {ms / base:.2f}x | {fmt(pms, 2)} | {fmt(p, 3)} | {fmt(r_, 3)} | "
      f"{fmt(f1, 3)} |")
EOF
}

median_ms() {  # planes.jsonl -> median time_ms
  python3 -c 'import json,statistics,sys; print(statistics.median(json.loads(l)["time_ms"] for l in open(sys.argv[1]) if l.strip()))' "$1"
}

ROWS=()
BASE_MS=""
for RES in $RESOLUTIONS; do
  W="${RES%x*}"
  H="${RES#*x}"
  SEQ="$OUT/seq_$RES"
  echo "bench_resolution.sh: rendering $PRESET, $FRAMES frames at $RES (hfov $HFOV deg)" >&2
  "$STRUX" synth --preset "$PRESET" --frames "$FRAMES" --seed "$SEED" --width "$W" --height "$H" \
    --hfov-deg "$HFOV" --depth-bias "$DEPTH_BIAS" --out "$SEQ" --quiet >&2
  for SEG in $SEGMENTERS; do
    PRED="$OUT/pred_${RES}_$SEG"
    ARGS=(--segmenter "$SEG")
    if [[ "$SEG" == labels ]]; then
      if [[ ! -d "$SEQ/label_pred" ]]; then
        echo "bench_resolution.sh: $SEQ has no label_pred/, skipping --segmenter labels" >&2
        continue
      fi
      ARGS+=(--labels "$SEQ/label_pred" --confidence "$SEQ/confidence")
    fi
    echo "bench_resolution.sh: strux detect --sync ${ARGS[*]} at $RES" >&2
    $TASKSET "$STRUX" detect --dataset "tum:$SEQ" --out "$PRED" --sync --quiet "${ARGS[@]}" >&2
    "$STRUX" eval frames --gt "$SEQ" --pred "$PRED" --json "$PRED/eval_frames.json" >/dev/null
    if [[ -z "$BASE_MS" && "$SEG" == none ]]; then BASE_MS="$(median_ms "$PRED/planes.jsonl")"; fi
    ROWS+=("$(row "$RES" "$SEG" "$PRED" "$PRED/eval_frames.json" "$BASE_MS" "$HFOV")")
  done
  [[ "$KEEP" == 1 ]] || rm -rf "$SEQ"
done

echo
FIRST="${RESOLUTIONS%% *}"
echo "Preset $PRESET, seed $SEED, $FRAMES frames, depth bias $DEPTH_BIAS, hfov $HFOV deg (square" \
     "pixels), strux detect --sync${TASKSET:+ under '$TASKSET'}, tree" \
     "$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)" \
     "$(git -C "$ROOT" diff --quiet 2>/dev/null || echo '(+ local changes)')"
echo
echo "| resolution | vfov (deg) | segmenter | frames | planes/frame | components/frame |" \
     "detector ms (median) | x $FIRST (none) | pipeline ms (median) | P | R | F1 |"
echo "|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for R in "${ROWS[@]}"; do echo "$R"; done
