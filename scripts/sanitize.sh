#!/usr/bin/env bash
# Sanitizer builds of strux's own code (cmake/StruxSanitizers.cmake, option STRUX_SANITIZE) and
# their runs; the findings and timings are recorded in docs/hardening.md.
#   scripts/sanitize.sh [asan|tsan|all]   (default all)
#   asan: ASan + UBSan (float-cast-overflow included, the first finding aborts) build of every
#         strux target but the bench, and the whole test suite under it
#   tsan: TSan build of the pipeline and runtime tests and the CLI; those tests, then one
#         threaded `strux detect --segmenter none` run on a 7-Scenes sample (skipped when
#         the shared data is absent)
# Build folders: $STRUX_ASAN_DIR (build-asan), $STRUX_TSAN_DIR (build-tsan); $JOBS (nproc).
# Exit status non-zero on any build failure, failing test or sanitizer report.
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
case "$what" in asan|tsan|all) ;; *) echo "sanitize.sh: expected asan, tsan or all" >&2; exit 2 ;; esac
jobs=${JOBS:-$(nproc)}
asan_dir=${STRUX_ASAN_DIR:-build-asan}
tsan_dir=${STRUX_TSAN_DIR:-build-tsan}
data=${STRUX_SHARED_DATA_DIR:-$(cd .. && pwd)/shared/data}
# Lean builds: no bench, no Python module (an instrumented extension needs the runtime
# preloaded into python3), no fuzzers; -O1 comes with STRUX_SANITIZE.
common=(-DCMAKE_BUILD_TYPE=Release -DSTRUX_BUILD_BENCH=OFF -DSTRUX_WITH_PYTHON=OFF
        -DSTRUX_BUILD_FUZZERS=OFF -DSTRUX_SHARED_DATA_DIR="$data")
command -v ccache >/dev/null && common+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

timed() {  # timed NAME CMD...: runs CMD and prints its wall and CPU time (CPU / 2 = the wall
  local name=$1   # time on two idle cores, whatever the load of the machine it ran on)
  shift
  /usr/bin/time -f "sanitize.sh: $name: %e s wall, %U s user + %S s system" "$@"
}

run_asan() {
  timed "asan configure" cmake -S . -B "$asan_dir" "${common[@]}" -DSTRUX_SANITIZE="address;undefined" >/dev/null
  timed "asan build" cmake --build "$asan_dir" -j"$jobs"
  # detect_leaks: a leak in strux code fails its test too.
  ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=0:strict_string_checks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    timed "asan+ubsan tests" ctest --test-dir "$asan_dir" --output-on-failure -j"$jobs"
}

run_tsan() {
  timed "tsan configure" cmake -S . -B "$tsan_dir" "${common[@]}" -DSTRUX_SANITIZE=thread >/dev/null
  local targets=(pipeline_tests strux)
  timed "tsan build" cmake --build "$tsan_dir" -j"$jobs" --target "${targets[@]}"
  # pipeline_slam_runtime_tests exists only with the SLAM; build it when its target does.
  # The target list goes through a file: `... | grep -q` under pipefail fails when grep quits
  # early (SIGPIPE to cmake), which silently skipped this stage.
  cmake --build "$tsan_dir" --target help >"$tsan_dir/targets.txt"
  if grep -q pipeline_slam_runtime_tests "$tsan_dir/targets.txt"; then
    timed "tsan build slam runtime" cmake --build "$tsan_dir" -j"$jobs" --target pipeline_slam_runtime_tests
  fi
  export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:exitcode=66
  timed "tsan pipeline tests" "$tsan_dir"/tests/pipeline_tests
  if [ -x "$tsan_dir"/tests/pipeline_slam_runtime_tests ]; then
    timed "tsan slam runtime tests" "$tsan_dir"/tests/pipeline_slam_runtime_tests
  fi
  local seq="$data/redkitchen-150-199"
  if [ -d "$seq" ]; then
    local out
    out=$(mktemp -d)
    timed "tsan strux detect" "$tsan_dir"/bin/strux detect --dataset "7scenes:$seq" \
      --segmenter none --out "$out/rk"
    rm -rf "$out"
  else
    echo "sanitize.sh: $seq absent: TSan CLI run skipped"
  fi
}

# Plain if statements: inside an && list `set -e` would not stop the functions at a failure.
if [ "$what" != tsan ]; then run_asan; fi
if [ "$what" != asan ]; then run_tsan; fi
echo "sanitize.sh: $what clean"
