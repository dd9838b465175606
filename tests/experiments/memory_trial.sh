#!/usr/bin/env bash
# Resident memory of a long run: starts `cdm train ... --out DIR`, samples its RSS (VmRSS of
# /proc/PID/status) every INTERVAL seconds into OUT.csv (seconds, rss_kib, env_steps of the run's
# last metrics row) and prints the growth from the sample at a quarter of the run to the last one,
# the replay buffer (allocated whole when the run starts) and LibTorch's caches included.
#
#   tests/experiments/memory_trial.sh OUT.csv INTERVAL build/bin/cdm train --env pendulum --algo sac \
#       --steps 200000 --set schedule.replay_capacity=20000 --out runs/mem-sac
set -euo pipefail
if [ $# -lt 4 ]; then
  echo "usage: $0 OUT.csv INTERVAL CDM_PROGRAM train ... --out DIR" >&2
  exit 2
fi
out=$1 interval=$2
shift 2
dir=""
prev=""
for a in "$@"; do
  if [ "$prev" = "--out" ]; then dir=$a; fi
  prev=$a
done
if [ -z "$dir" ]; then
  echo "error: the command needs --out DIR (its metrics.csv gives the env steps)" >&2
  exit 2
fi
"$@" > "$out.log" 2>&1 &
pid=$!
start=$(date +%s.%N)
echo "seconds,rss_kib,env_steps" > "$out"
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  steps=$(tail -n 1 "$dir/metrics.csv" 2>/dev/null | cut -d, -f2 || true)
  [[ "$steps" =~ ^[0-9]+$ ]] || steps=0
  if [ -n "$rss" ]; then
    printf '%.1f,%s,%s\n' "$(echo "$(date +%s.%N) - $start" | bc)" "$rss" "$steps" >> "$out"
  fi
  sleep "$interval"
done
wait "$pid" || { echo "error: the run failed; its output is in $out.log" >&2; exit 1; }
awk -F, -v bound="${MAX_GROWTH_PERCENT:-5}" 'NR > 1 { t[NR] = $1; r[NR] = $2; n = NR }
  END {
    q = int(2 + (n - 2) / 4); peak = 0
    for (i = q; i <= n; ++i) if (r[i] > peak) peak = r[i]
    printf "samples %d; RSS at a quarter (%.0f s) %d KiB, at the end (%.0f s) %d KiB, peak after the quarter %d KiB; growth %+d KiB (%+.1f %%)\n",
           n - 1, t[q], r[q], t[n], r[n], peak, r[n] - r[q], 100 * (r[n] - r[q]) / r[q]
    if (100 * (peak - r[q]) / r[q] > bound) { printf "error: RSS grew by more than %s %%\n", bound; exit 1 }
  }' "$out"
