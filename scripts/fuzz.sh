#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang-14 into build-fuzz and runs each one over its
# corpus for a given time. Exits non-zero when a target crashes, leaks, times out or exceeds the
# memory limit (libFuzzer's exit code), or when the build fails. docs/fuzzing.md has the details.
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     (default 30 s each, all targets)
#
# Environment: STRUX_FUZZ_BUILD_DIR (default <repo>/build-fuzz), STRUX_FUZZ_JOBS (build jobs, 1),
# STRUX_SHARED_DATA_DIR (real samples added to the working corpus when present, default
# <repo>/../shared/data), STRUX_FUZZ_NICE (nice level of the runs, default 19).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${STRUX_FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="${STRUX_FUZZ_JOBS:-1}"
shared="${STRUX_SHARED_DATA_DIR:-$root/../shared/data}"
nice_level="${STRUX_FUZZ_NICE:-19}"
seconds="${1:-30}"
[[ $# -gt 0 ]] && shift
all=(fuzz_depth_png fuzz_label_png fuzz_color_image fuzz_trajectory fuzz_pose_matrix
     fuzz_associations fuzz_intrinsics fuzz_config_yaml fuzz_scene fuzz_components_jsonl
     fuzz_model_yaml)
targets=("$@")
[[ ${#targets[@]} -eq 0 ]] && targets=("${all[@]}")
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [[ "$seconds" -lt 1 ]]; then
  echo "fuzz.sh: SECONDS must be a positive integer (got '$seconds')" >&2
  exit 2
fi
command -v clang++-14 >/dev/null || { echo "fuzz.sh: clang++-14 not found" >&2; exit 2; }

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++-14 \
  -DSTRUX_BUILD_FUZZERS=ON -DBUILD_TESTING=OFF -DSTRUX_BUILD_APPS=OFF -DSTRUX_WITH_SLAM=OFF \
  -DSTRUX_WITH_PYTHON=OFF \
  -DSTRUX_BUILD_BENCH=OFF "${launcher[@]}" >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log" >&2; exit 1; }
cmake --build "$build" -j"$jobs" --target "${targets[@]}"

# Real samples (not committed, ../shared/data/README.md) join the working corpus when present.
add_shared() {  # target, files...
  local dir="$1"; shift
  for f in "$@"; do [[ -f "$f" ]] && cp -n "$f" "$dir/" 2>/dev/null || true; done
}

# The dataset-index targets write scratch folders under TMPDIR; keep them in the build tree.
scratch="$build/tmp"
mkdir -p "$scratch"
trap 'rm -rf "$scratch"' EXIT
export TMPDIR="$scratch"

status=0
summary="$build/fuzz-summary.txt"
: >"$summary"
for t in "${targets[@]}"; do
  work="$build/corpus/$t"
  artifacts="$build/artifacts/$t/"
  mkdir -p "$work" "$artifacts"
  sf="$shared/single-frames"
  case "$t" in
    fuzz_depth_png) add_shared "$work" "$sf/tum/TUM_depth.png" "$sf/nyu/NYU_depth.pgm" ;;
    fuzz_color_image) add_shared "$work" "$sf/sun/SUN_color.jpg" "$sf/nyu/NYU_color.ppm" ;;
    fuzz_pose_matrix) add_shared "$work" "$shared/redkitchen-150-199/frame-000150.pose.txt" ;;
    fuzz_intrinsics) add_shared "$work" "$shared/redkitchen-150-199/camera-intrinsics.txt" ;;
  esac
  log="$build/$t.log"
  echo "== $t: ${seconds} s"
  rc=0
  nice -n "$nice_level" "$build/fuzz/$t" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts" \
    "$work" "$root/fuzz/corpus/$t" >"$log" 2>&1 || rc=$?
  stats="$(grep -E '^#[0-9]+.*(DONE|pulse|NEW|REDUCE|INITED)' "$log" | tail -1 || true)"
  execs="$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}' || true)"
  line="$t rc=$rc execs=${execs:-?} corpus=$(ls "$work" | wc -l) last: ${stats:-none}"
  echo "$line" | tee -a "$summary"
  if [[ $rc -ne 0 ]]; then
    status=1
    grep -E 'ERROR|SUMMARY|Test unit written' "$log" | head -20 >&2 || true
  fi
done
exit "$status"
