#!/usr/bin/env bash
# Slurm time limits and requeues on a real single-node cluster (slurm_cluster.sh), each against the
# same run trained without interruption by the local backend:
#  - limit:   tasks with a one-minute time limit (--time=1) and --slurm-warning 40: each is warned,
#             checkpoints and requeues itself until its run has finished;
#  - requeue: a running task requeued with `scontrol requeue`, as preemption does: its run
#             checkpoints on Slurm's SIGTERM and resumes when Slurm starts the task again.
# Both must end with every metrics.csv equal to the uninterrupted run's in every column but the
# wall-clock ones. Slurm makes a requeued job eligible again two minutes after its requeue, so the
# test takes several minutes.
# Exits 77 (CTest: skipped) with the reason where the cluster cannot start.
# Usage: slurm_requeue_test.sh BINARY_DIR SOURCE_DIR
set -euo pipefail
cdm="$1/bin/cdm"
here="$2/tests/experiments"
state=$(mktemp -d /tmp/cdm-slurm-requeue.XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  bash "$here/slurm_cluster.sh" stop "$state" || true
  rm -rf "$state"
}
trap cleanup EXIT

set +e
env_line=$(bash "$here/slurm_cluster.sh" start "$state")
rc=$?
set -e
if [ "$rc" -ne 0 ]; then
  echo "slurm_requeue_test: skipped: the single-node Slurm cluster did not start (exit $rc; see above)"
  exit 77
fi
eval "$env_line"

# One SAC run of about a minute of CPU: longer than the tasks' time limit less its warning.
cat > "$state/grid.yaml" <<'GRID'
base:
  algo: sac
  env.name: pendulum
  steps: 12000
  eval.episodes: 1
  schedule.warmup_steps: 100
  schedule.iteration_steps: 100
axes:
  seed: [0]
GRID
run=pendulum-sac-s0

"$cdm" sweep --grid "$state/grid.yaml" --out "$state/whole" --jobs 1 > "$state/whole.log" 2>&1 &
pids+=($!)
"$cdm" sweep --backend slurm --grid "$state/grid.yaml" --out "$state/limit" --poll 1 --slurm-warning 40 \
  --slurm-args "--time=1" > "$state/limit.log" 2>&1 &
pids+=($!)
"$cdm" sweep --backend slurm --grid "$state/grid.yaml" --out "$state/requeue" --poll 1 --slurm-warning 0 \
  > "$state/requeue.log" 2>&1 &
pids+=($!)

# Requeue the second sweep's task once its run has written a few metrics rows.
job=""
requeued=0
for _ in $(seq 1 1500); do
  if [ -z "$job" ]; then
    job=$(sed -n 's/^sweep: submitted job array \([0-9]*\) .*/\1/p' "$state/requeue.log" | head -n 1)
  fi
  if [ -n "$job" ] && [ "$requeued" -eq 0 ] && [ "$({ wc -l < "$state/requeue/$run/metrics.csv"; } 2>/dev/null || echo 0)" -ge 4 ]; then
    scontrol requeue "${job}_0"
    requeued=1
    echo "slurm_requeue_test: requeued running task ${job}_0"
  fi
  alive=0
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
  [ "$alive" -eq 0 ] && break
  sleep 1
done

status=0
for i in 0 1 2; do
  name=$([ $i -eq 0 ] && echo whole || { [ $i -eq 1 ] && echo limit || echo requeue; })
  if ! wait "${pids[$i]}"; then
    echo "FAIL: the $name sweep failed:"
    cat "$state/$name.log"
    status=1
  fi
done
pids=()
[ "$status" -eq 0 ] || exit 1
[ "$requeued" -eq 1 ] || { echo "FAIL: the requeue sweep's run never wrote 4 metrics rows"; exit 1; }
# A task that had to be resubmitted lost its requeue.
for name in limit requeue; do
  if grep -q "resubmitting it once" "$state/$name.log"; then echo "FAIL: the $name sweep resubmitted a task:"; cat "$state/$name.log"; exit 1; fi
done

# The metrics without wall-clock columns (wall_s, *_ms, *_per_s).
untimed() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) t[i] = ($i == "wall_s" || $i ~ /_ms$/ || $i ~ /_per_s$/) }
           { s = ""; for (i = 1; i <= NF; i++) if (!t[i]) s = s $i ","; print s }' "$1"
}
rows=$(($(wc -l < "$state/whole/$run/metrics.csv") - 1))
warned=$(grep -c "stopped before its time limit; requeueing it" "$state/limit/$run/sweep.log" || true)
stopped=$(grep -c "interrupted by SIGTERM" "$state/requeue/$run/sweep.log" || true)
echo "slurm_requeue_test: time limit: $warned warned stops and requeues; scontrol requeue: $stopped stop(s)"
[ "$warned" -ge 1 ] || { echo "FAIL: no task was warned before its time limit"; cat "$state/limit/$run/sweep.log"; exit 1; }
[ "$stopped" -ge 1 ] || { echo "FAIL: the requeued task's run did not stop at a checkpoint"; cat "$state/requeue/$run/sweep.log"; exit 1; }
for name in limit requeue; do
  grep -q '"status": "finished"' "$state/$name/$run/summary.json" || { echo "FAIL: the $name run did not finish"; exit 1; }
  if ! diff <(untimed "$state/whole/$run/metrics.csv") <(untimed "$state/$name/$run/metrics.csv") > "$state/$name.diff"; then
    echo "FAIL: the $name run's metrics differ from the uninterrupted run's:"
    head -n 20 "$state/$name.diff"
    exit 1
  fi
  echo "slurm_requeue_test: $name: $rows metrics rows identical to the uninterrupted run's"
done
echo "slurm_requeue_test: passed"
