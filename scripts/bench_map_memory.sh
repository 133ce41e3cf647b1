#!/usr/bin/env bash
# Resident memory of `strux map` over a long sequence (docs/benchmarks.md, issue 10): runs the
# map on SEQ (a TUM folder, e.g. a 20,000-frame `strux synth` walk), samples VmRSS every
# second, and prints the RSS at the middle and at the end of the run and the growth over the
# second half. The run is on one core (taskset) so that time is proportional to frames.
#   scripts/bench_map_memory.sh SEQ OUT [extra strux map options...]
set -euo pipefail
seq=${1:?usage: bench_map_memory.sh SEQ OUT [options]}
out=${2:?usage: bench_map_memory.sh SEQ OUT [options]}
shift 2
strux="$(dirname "$0")/../build/bin/strux"
log="$out.rss.tsv"
mkdir -p "$(dirname "$out")"
taskset -c 0 "$strux" map --dataset "tum:$seq" --out "$out" --no-masks --sync --quiet "$@" &
pid=$!
start=$(date +%s%N)
: > "$log"
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [ -n "$rss" ] && echo "$(( ($(date +%s%N) - start) / 1000000 )) $rss" >> "$log"
  sleep 1
done
wait "$pid"
awk 'NR > 0 {t[NR] = $1 / 1000; r[NR] = $2; n = NR}
     END {
       if (n < 4) { print "run too short to sample"; exit 1 }
       half = t[n] / 2; mid = 0; peak2 = 0; peak = 0
       for (i = 1; i <= n; i++) {
         if (t[i] <= half) mid = r[i]
         if (t[i] > half && r[i] > peak2) peak2 = r[i]
         if (r[i] > peak) peak = r[i]
       }
       printf "samples %d over %.0f s; RSS at the middle %.1f MB, peak of the second half %.1f MB, growth %.1f %%; peak %.1f MB\n",
              n, t[n], mid / 1024, peak2 / 1024, 100 * (peak2 - mid) / mid, peak / 1024
     }' "$log"
