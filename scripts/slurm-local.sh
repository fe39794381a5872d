#!/usr/bin/env bash
# A one-node Slurm on this machine, for trying and testing the planned experiments' job arrays
# (docs/scale-out.md): munged, slurmctld and slurmd on localhost, everything (key, sockets,
# slurm.conf, state, logs) in one temporary folder, nothing in /etc.
#   scripts/slurm-local.sh start       starts it; the last line printed is SLURM_CONF=<folder>/slurm.conf
#                                      (export it, then sbatch / squeue / sinfo use this cluster)
#   scripts/slurm-local.sh stop FOLDER stops the daemons started in FOLDER and removes it
# Needs root (slurmd starts the jobs as their users) and Debian's slurm-wlm and munge
# (scripts/install-deps.sh). Exit code 3 with a one-line reason when it cannot start here.
set -euo pipefail

die() { echo "slurm-local: $*" >&2; exit "${2:-1}"; }
cannot() { echo "slurm-local: cannot start: $*" >&2; exit 3; }

# A TCP port on 127.0.0.1 that nothing listens on, from a range away from Slurm's defaults (so a
# real Slurm on the machine is not disturbed).
free_port() {
  local p
  for _ in $(seq 1 200); do
    p=$((20000 + RANDOM % 20000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then echo "$p"; return 0; fi
  done
  cannot "no free TCP port found"
}

write_conf() {
  local dir=$1 cpus=$2 mem_mb=$3 ctld_port=$4 slurmd_port=$5
  cat >"$dir/slurm.conf" <<EOF
# Written by scripts/slurm-local.sh: one node, localhost, no accounting, no cgroups.
ClusterName=rsslam-local
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/localnode
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
ReturnToService=2
KillWait=5
MinJobAge=60
NodeName=localnode NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=localnode Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
  [[ $(id -u) -eq 0 ]] || cannot "needs root (slurmd starts jobs as their users)"
  for b in munged slurmctld slurmd sbatch sinfo scontrol; do
    command -v "$b" >/dev/null 2>&1 || PATH=$PATH:/usr/sbin command -v "$b" >/dev/null 2>&1 ||
      cannot "$b not installed (bash scripts/install-deps.sh)"
  done
  export PATH=$PATH:/usr/sbin
  local dir
  dir=$(mktemp -d "${TMPDIR:-/tmp}/rsslam-slurm.XXXXXX")
  mkdir -p "$dir/munge" "$dir/state" "$dir/spool/localnode" "$dir/log"
  chmod 700 "$dir/munge"
  # The cluster's shared secret: random, readable by its owner only (munged refuses otherwise).
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
  munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" \
    --seed-file="$dir/munge/munged.seed" ||
    { cat "$dir/log/munged.log" >&2 2>/dev/null || true; rm -rf "$dir"; cannot "munged did not start"; }

  local cpus mem_mb
  cpus=$(nproc)
  mem_mb=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
  write_conf "$dir" "$cpus" "$mem_mb" "$(free_port)" "$(free_port)"
  export SLURM_CONF=$dir/slurm.conf
  slurmctld || { tail -5 "$dir/log/slurmctld.log" >&2 || true; stop "$dir"; cannot "slurmctld did not start"; }
  slurmd -N localnode || { tail -5 "$dir/log/slurmd.log" >&2 || true; stop "$dir"; cannot "slurmd did not start"; }

  # Ready when the node takes jobs (a few seconds: slurmd registers with slurmctld).
  local state=""
  for _ in $(seq 1 60); do
    state=$(sinfo -h -N -o '%t' 2>/dev/null | head -1 || true)
    [[ $state == idle* || $state == mix* ]] && break
    sleep 0.5
  done
  if [[ $state != idle* && $state != mix* ]]; then
    tail -5 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
    stop "$dir"
    cannot "the node did not become idle (state '${state:-none}')"
  fi
  echo "slurm-local: one node ($cpus CPUs, $mem_mb MB) up in $dir"
  echo "SLURM_CONF=$dir/slurm.conf"
}

stop() {
  local dir=${1:-}
  [[ -n $dir && -f $dir/slurm.conf ]] || die "stop: expected the folder that start printed" 2
  # Jobs still queued or running end first (their steps would outlive slurmd otherwise).
  SLURM_CONF=$dir/slurm.conf PATH=$PATH:/usr/sbin scancel --quiet --user="$(id -un)" 2>/dev/null || true
  local pidfile pid
  for pidfile in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munge/munged.pid"; do
    [[ -f $pidfile ]] || continue
    pid=$(cat "$pidfile")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 1 50); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
    kill -9 "$pid" 2>/dev/null || true
  done
  rm -rf "$dir"
  echo "slurm-local: stopped"
}

case "${1:-}" in
  start) start ;;
  stop) stop "${2:-}" ;;
  *) die "usage: $0 start | stop FOLDER" 2 ;;
esac
