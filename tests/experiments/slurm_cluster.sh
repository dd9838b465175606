#!/usr/bin/env bash
# Bring up / tear down a private single-node Slurm cluster (munged, slurmctld,
# slurmd) whose config, state, sockets, pid files and logs all live under
# STATE_DIR. Meant for CI tests of the Slurm sweep backend.
#
#   slurm_cluster.sh start STATE_DIR   # prints "export SLURM_CONF=..." on stdout
#   slurm_cluster.sh stop  STATE_DIR   # idempotent
#
# Typical use:
#   out=$(tests/experiments/slurm_cluster.sh start "$dir") || exit $?   # 77 = skip
#   eval "$out"; ...sbatch/squeue...; tests/experiments/slurm_cluster.sh stop "$dir"
#
# start exits 77 with a one-line "slurm_cluster: skip: ..." on stderr when the
# cluster cannot be brought up (after stopping whatever it had started).
# Installs Debian's slurm-wlm and munge with apt-get when missing (root only).
# The system munge key (/etc/munge/munge.key) and daemons are left alone.
# SLURM_CLUSTER_TIMEOUT (default 60) bounds the wait for the node to go idle.
set -euo pipefail

readonly PROG=slurm_cluster
readonly START_TIMEOUT_S=${SLURM_CLUSTER_TIMEOUT:-60}

die_usage() {
  echo "usage: $0 {start|stop} STATE_DIR" >&2
  exit 2
}

# Last non-empty line of a log file (for skip messages).
last_line() {
  if [[ -s $1 ]]; then
    grep -v '^[[:space:]]*$' "$1" | tail -n 1 || true
  else
    echo "(no log: $1)"
  fi
}

# Is a TCP port bound for listening (IPv4 or IPv6)? Reads /proc, no ss needed.
port_in_use() {
  local hex
  hex=$(printf '%04X' "$1")
  cat /proc/net/tcp /proc/net/tcp6 2>/dev/null |
    awk -v p=":$hex" '$4 == "0A" && substr($2, length($2) - 4) == p { f = 1 } END { exit !f }'
}

# Pid from a pid file if that process is alive and is the expected program.
live_pid() {
  local pidfile=$1 name=$2 pid comm
  [[ -s $pidfile ]] || return 1
  pid=$(tr -dc '0-9' <"$pidfile")
  [[ -n $pid ]] || return 1
  comm=$(cat "/proc/$pid/comm" 2>/dev/null) || return 1
  [[ $comm == "$name" ]] || return 1
  echo "$pid"
}

# Wait until a pid is gone; SIGKILL it after $2 seconds.
wait_gone() {
  local pid=$1 secs=$2 i
  for ((i = 0; i < secs * 10; i++)); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
  kill -KILL "$pid" 2>/dev/null || true
  for ((i = 0; i < 50; i++)); do
    kill -0 "$pid" 2>/dev/null || return 0
    sleep 0.1
  done
}

# SIGTERM the daemons named by "pidfile:name" arguments together (each takes
# ~2 s to shut down), then wait for all of them.
stop_daemons() {
  local arg pid pids=()
  for arg in "$@"; do
    if pid=$(live_pid "${arg%:*}" "${arg##*:}"); then
      kill -TERM "$pid" 2>/dev/null || true
      pids+=("$pid")
    fi
  done
  for pid in "${pids[@]}"; do
    wait_gone "$pid" 20
  done
  for arg in "$@"; do
    rm -f "${arg%:*}"
  done
}

# Pids of the slurmstepd processes of this cluster (they inherit SLURM_CONF
# from our slurmd).
cluster_stepds() {
  local conf=$1 f pid comm
  for f in /proc/[0-9]*/comm; do
    read -r comm 2>/dev/null <"$f" || continue
    [[ $comm == slurmstepd ]] || continue
    pid=${f#/proc/}
    pid=${pid%/comm}
    if tr '\0' '\n' 2>/dev/null <"/proc/$pid/environ" | grep -qxF "SLURM_CONF=$conf"; then
      echo "$pid"
    fi
  done
}

# The given pids and all their descendants.
with_descendants() {
  local -A parent=()
  local f stat rest pid
  for f in /proc/[0-9]*/stat; do
    read -r stat 2>/dev/null <"$f" || continue
    pid=${stat%% *}
    rest=${stat##*) } # "S PPID ..." after the (comm) field
    rest=${rest#* }
    parent[$pid]=${rest%% *}
  done
  local -a todo=("$@") out=()
  while ((${#todo[@]})); do
    pid=${todo[0]}
    todo=("${todo[@]:1}")
    out+=("$pid")
    for f in "${!parent[@]}"; do
      [[ ${parent[$f]} == "$pid" ]] && todo+=("$f")
    done
  done
  echo "${out[@]}"
}

cmd_stop() {
  local dir=$1 conf steps
  conf=$dir/slurm.conf
  [[ -d $dir ]] || return 0
  # Cancel leftover jobs while the controller is up and let their steps end.
  if [[ -f $conf ]] && live_pid "$dir/slurmctld.pid" slurmctld >/dev/null; then
    local jobs
    jobs=$(SLURM_CONF=$conf timeout 10 squeue -h -o %A 2>/dev/null || true)
    if [[ -n $jobs ]]; then
      # shellcheck disable=SC2086  # word splitting of job ids is intended
      SLURM_CONF=$conf timeout 10 scancel $jobs 2>/dev/null || true
      for _ in {1..75}; do
        [[ -z $(cluster_stepds "$conf") ]] && break
        sleep 0.2
      done
    fi
  fi
  stop_daemons "$dir/slurmd.pid:slurmd" "$dir/slurmctld.pid:slurmctld"
  # Steps that did not end: kill them with their job processes.
  steps=$(cluster_stepds "$conf")
  if [[ -n $steps ]]; then
    # shellcheck disable=SC2046,SC2086  # pid lists are meant to split
    kill -KILL $(with_descendants $steps) 2>/dev/null || true
  fi
  stop_daemons "$dir/munged.pid:munged"
  rm -f "$dir/munge.socket" "$dir/munge.socket.lock"
}

# Failure during start: stop what was started, print one line, exit 77.
skip() {
  trap - EXIT
  cmd_stop "$STATE_DIR" >/dev/null 2>&1 || true
  echo "$PROG: skip: $*" >&2
  exit 77
}

ensure_packages() {
  local missing=0 c
  for c in munged slurmctld slurmd sinfo sbatch squeue scontrol; do
    command -v "$c" >/dev/null 2>&1 || missing=1
  done
  ((missing)) || return 0
  command -v apt-get >/dev/null 2>&1 || skip "slurm-wlm/munge not installed and no apt-get"
  local log=$STATE_DIR/apt.log
  local install=(apt-get install -y -q --no-install-recommends slurm-wlm munge)
  if ! DEBIAN_FRONTEND=noninteractive "${install[@]}" >"$log" 2>&1; then
    # Most likely no package lists yet; refresh them once and retry.
    apt-get update -q >>"$log" 2>&1 || skip "apt-get update failed: $(last_line "$log")"
    DEBIAN_FRONTEND=noninteractive "${install[@]}" >>"$log" 2>&1 ||
      skip "apt-get install slurm-wlm munge failed: $(last_line "$log")"
  fi
  for c in munged slurmctld slurmd sinfo sbatch squeue scontrol; do
    command -v "$c" >/dev/null 2>&1 || skip "$c missing after installing slurm-wlm munge"
  done
}

start_munged() {
  local key=$STATE_DIR/munge.key sock=$STATE_DIR/munge.socket i
  ((${#sock} < 100)) || skip "munge socket path too long (${#sock} chars): $sock"
  if command -v mungekey >/dev/null 2>&1; then
    mungekey --create --force --keyfile="$key" >>"$STATE_DIR/munged.log" 2>&1 ||
      skip "mungekey failed: $(last_line "$STATE_DIR/munged.log")"
  else
    (umask 077 && head -c 1024 /dev/urandom >"$key")
  fi
  chmod 0600 "$key"
  # -f: we run as root in a private directory that munged may find too
  # restrictive (it wants o+x on the socket directory); warnings go to the log.
  munged -f --socket="$sock" --key-file="$key" --pid-file="$STATE_DIR/munged.pid" \
    --log-file="$STATE_DIR/munged.log" --seed-file="$STATE_DIR/munged.seed" \
    </dev/null >>"$STATE_DIR/munged.log" 2>&1 ||
    skip "munged did not start: $(last_line "$STATE_DIR/munged.log")"
  for ((i = 0; i < 100; i++)); do
    [[ -S $sock ]] && live_pid "$STATE_DIR/munged.pid" munged >/dev/null && return 0
    sleep 0.1
  done
  skip "munged socket did not appear: $(last_line "$STATE_DIR/munged.log")"
}

# First free pair (p, p+1) from 16817 on.
pick_ports() {
  local p
  for ((p = 16817; p < 16917; p += 2)); do
    if ! port_in_use "$p" && ! port_in_use $((p + 1)); then
      echo "$p"
      return 0
    fi
  done
  return 1
}

write_conf() {
  local host=$1 port=$2 hw
  # Hardware as slurmd sees it, e.g. "CPUs=2 Boards=1 ... RealMemory=24104".
  hw=$(slurmd -C 2>/dev/null | head -n 1 | tr ' ' '\n' |
    grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore|RealMemory)=' |
    tr '\n' ' ') || true
  [[ $hw == *CPUs=* ]] || skip "slurmd -C gave no hardware description"
  cat >"$STATE_DIR/slurm.conf" <<EOF
# Generated by $PROG.sh: private single-node test cluster.
ClusterName=cdmtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$STATE_DIR/munge.socket
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$STATE_DIR/ctld
SlurmdSpoolDir=$STATE_DIR/spool
SlurmctldPidFile=$STATE_DIR/slurmctld.pid
SlurmdPidFile=$STATE_DIR/slurmd.pid
SlurmctldLogFile=$STATE_DIR/slurmctld.log
SlurmdLogFile=$STATE_DIR/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$STATE_DIR/plugstack.conf
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Default 3 s batching of scheduling passes makes short test jobs crawl.
SchedulerParameters=batch_sched_delay=0
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 ${hw}State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  # Empty SPANK stack: keeps /etc/slurm/plugstack.conf(.d) out of the picture.
  : >"$STATE_DIR/plugstack.conf"
}

cmd_start() {
  local host port state i t0 d
  t0=$(date +%s)
  trap 'skip "unexpected error (line $LINENO)"' EXIT
  mkdir -p "$STATE_DIR" 2>/dev/null || skip "cannot create $STATE_DIR"
  STATE_DIR=$(cd "$STATE_DIR" && pwd -P)
  [[ $STATE_DIR != *[[:space:]]* ]] || skip "STATE_DIR must not contain whitespace: $STATE_DIR"
  cmd_stop "$STATE_DIR" # a leftover cluster in the same directory
  # The daemons run as root (SlurmUser=root), as does apt-get.
  [[ $(id -u) -eq 0 ]] || skip "must run as root"
  ensure_packages
  host=$(hostname -s 2>/dev/null) || skip "hostname -s failed"
  [[ -n $host ]] || skip "empty hostname"
  rm -rf "$STATE_DIR/ctld" "$STATE_DIR/spool"
  mkdir -p "$STATE_DIR/ctld" "$STATE_DIR/spool"
  rm -f "$STATE_DIR"/{slurmctld,slurmd,munged}.log
  start_munged
  port=$(pick_ports) || skip "no free port pair in 16817-16918"
  write_conf "$host" "$port"
  export SLURM_CONF=$STATE_DIR/slurm.conf

  slurmctld -f "$SLURM_CONF" </dev/null >>"$STATE_DIR/slurmctld.log" 2>&1 ||
    skip "slurmctld did not start: $(last_line "$STATE_DIR/slurmctld.log")"
  slurmd -f "$SLURM_CONF" </dev/null >>"$STATE_DIR/slurmd.log" 2>&1 ||
    skip "slurmd did not start: $(last_line "$STATE_DIR/slurmd.log")"

  # Wait for the node to register and become idle.
  for ((i = 0; ; i++)); do
    state=$(timeout 5 sinfo -h -N -n "$host" -o %t 2>/dev/null || true)
    [[ $state == idle ]] && break
    # A daemon is gone once its pid file names a dead process, or if it has
    # written none after 10 s (the forked daemon writes it a moment later).
    for d in slurmctld slurmd; do
      live_pid "$STATE_DIR/$d.pid" "$d" >/dev/null && continue
      if [[ -s $STATE_DIR/$d.pid ]] || ((i >= 20)); then
        skip "$d exited: $(last_line "$STATE_DIR/$d.log")"
      fi
    done
    (($(date +%s) - t0 < START_TIMEOUT_S)) ||
      skip "node $host not idle after ${START_TIMEOUT_S}s (state '${state:-none}'): $(last_line "$STATE_DIR/slurmd.log")"
    sleep 0.5
  done
  trap - EXIT
  echo "$PROG: cluster up on $host:$port in $(($(date +%s) - t0))s, logs in $STATE_DIR" >&2
  echo "export SLURM_CONF=$SLURM_CONF"
}

[[ $# -eq 2 && -n $2 ]] || die_usage
STATE_DIR=$2
case $1 in
  start) cmd_start ;;
  stop)
    [[ -d $STATE_DIR ]] && STATE_DIR=$(cd "$STATE_DIR" && pwd -P)
    cmd_stop "$STATE_DIR"
    ;;
  *) die_usage ;;
esac
