#!/usr/bin/env bash
# `cdm sweep --backend slurm` on a real single-node Slurm cluster started on this machine
# (slurm_cluster.sh): a 4-run sweep of tiny runs, then a sweep whose failing run is resubmitted once.
# Exits 77 (CTest: skipped) with the reason where the cluster cannot start.
# Usage: slurm_sweep_test.sh BINARY_DIR SOURCE_DIR
set -euo pipefail
cdm="$1/bin/cdm"
here="$2/tests/experiments"
state=$(mktemp -d /tmp/cdm-slurm.XXXXXX)
cleanup() { bash "$here/slurm_cluster.sh" stop "$state" || true; rm -rf "$state"; }
trap cleanup EXIT

set +e
env_line=$(bash "$here/slurm_cluster.sh" start "$state")
rc=$?
set -e
if [ "$rc" -ne 0 ]; then
  echo "slurm_sweep_test: skipped: the single-node Slurm cluster did not start (exit $rc; see above)"
  exit 77
fi
eval "$env_line"

cat > "$state/grid.yaml" <<'GRID'
base:
  algo: sac
  steps: 300
  eval.episodes: 1
  schedule.warmup_steps: 100
  schedule.iteration_steps: 100
  sac.hidden_width: 16
  sac.batch_size: 32
axes:
  env.name: [pendulum, cartpole_continuous]
  seed: [0, 1]
GRID
"$cdm" sweep --backend slurm --grid "$state/grid.yaml" --out "$state/sweep" --poll 0.5 --slurm-args "--time=10"
for run in pendulum-sac-s0 pendulum-sac-s1 cartpole_continuous-sac-s0 cartpole_continuous-sac-s1; do
  grep -q '"status": "finished"' "$state/sweep/$run/summary.json" || { echo "FAIL: $run did not finish"; exit 1; }
  [ -f "$state/sweep/$run/checkpoints/latest.pt" ] || { echo "FAIL: $run has no checkpoint"; exit 1; }
done
echo "slurm_sweep_test: 4 runs finished through Slurm"

# A run that fails (a device no machine has) is resubmitted once, then reported.
cat >> "$state/grid.yaml" <<'GRID'
variants:
  sac: {algo: sac}
  gpu: {algo: sac, device: "cuda:63"}
GRID
set +e
"$cdm" sweep --backend slurm --grid "$state/grid.yaml" --out "$state/sweep2" --poll 0.5 > "$state/second.log" 2>&1
rc=$?
set -e
cat "$state/second.log"
[ "$rc" -eq 1 ] || { echo "FAIL: a sweep with failing runs exited $rc, not 1"; exit 1; }
grep -q "resubmitting it once" "$state/second.log" || { echo "FAIL: no resubmission"; exit 1; }
grep -q "failed again" "$state/second.log" || { echo "FAIL: the failure was not reported"; exit 1; }
grep -q "error: 4 of 8 runs failed" "$state/second.log" || { echo "FAIL: no summary of the failures"; exit 1; }
echo "slurm_sweep_test: passed"
