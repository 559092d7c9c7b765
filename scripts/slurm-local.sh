#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for the tests of `waco tune
# --backend slurm` (docs/tuning.md, "On a Slurm cluster").
#
#   scripts/slurm-local.sh up     [DIR]   start munged, slurmctld, slurmd; print `export SLURM_CONF=...`
#   scripts/slurm-local.sh down   [DIR]   cancel the jobs, stop every process of this cluster
#   scripts/slurm-local.sh status [DIR]   the daemons and the node; exit 0 when up, 3 when not
#
# Everything (configuration, munge key and socket, state, spool, pid and log
# files) lives under DIR (default $WACO_SLURM_DIR, else /tmp/waco-slurm-$UID);
# nothing under /etc is read or written, no systemd. The daemons run in the
# background, detached, recorded by PID in DIR/run/*.pid. `up` prints the one
# line `export SLURM_CONF=DIR/etc/slurm.conf` on stdout (everything else goes to
# stderr), so `eval "$(scripts/slurm-local.sh up DIR)"` points the Slurm commands
# at it. `down` is safe to call twice, after a failed `up`, or on a folder that
# never had a cluster.
#
# Environment (two clusters on one machine need different ports and folders):
#   WACO_SLURM_CTLD_PORT  slurmctld's TCP port (default 6817)
#   WACO_SLURM_NODE_PORT  slurmd's TCP port    (default 6818)
#   WACO_SLURM_WAIT_S     how long `up` waits for the node to be idle (default 30)
#   WACO_SLURM_CPUS       CPUs the node offers (default: nproc)
#
# Facts behind the configuration: ../shared/notes/slurm.md (Slurm 22.05, Debian 12).
set -euo pipefail

readonly DAEMONS=(slurmd slurmctld munged)   # stop order: node, controller, then authentication
readonly TERM_GRACE_S=10                     # SIGTERM, then SIGKILL after this
readonly CANCEL_WAIT_S=15                    # `down`: how long the cancelled jobs may take to leave
readonly SOCKET_PATH_MAX=107                 # sun_path is 108 bytes with its NUL

die() { echo "slurm-local: $*" >&2; exit 1; }
say() { echo "slurm-local: $*" >&2; }

action="${1:-}"
dir="${2:-${WACO_SLURM_DIR:-/tmp/waco-slurm-$(id -u)}}"
case "$action" in up | down | status) ;; *) die "usage: $0 up|down|status [DIR]" ;; esac
mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"
ctld_port="${WACO_SLURM_CTLD_PORT:-6817}"
node_port="${WACO_SLURM_NODE_PORT:-6818}"
wait_s="${WACO_SLURM_WAIT_S:-30}"
cpus="${WACO_SLURM_CPUS:-$(nproc)}"
conf="$dir/etc/slurm.conf"
sock="$dir/run/munge.socket"
# Every daemon carries this in its environment: `down` signals a recorded PID
# only when its process carries it (never a reused PID).
marker="WACO_SLURM_LOCAL=$dir"

for v in ctld_port node_port wait_s cpus; do
  [[ "${!v}" =~ ^[0-9]+$ ]] || die "$v must be a whole number, got '${!v}'"
done
[ "$ctld_port" != "$node_port" ] || die "WACO_SLURM_CTLD_PORT and WACO_SLURM_NODE_PORT are both $ctld_port"

# A process is alive when /proc has it and it is not a zombie (an orphan here
# may stay a zombie for a while: kill -0 would call it alive).
alive() {
  local stat
  stat="$(cat "/proc/$1/stat" 2>/dev/null)" || return 1
  stat="${stat##*) }"
  [ "${stat%% *}" != "Z" ]
}
ours() { tr '\0' '\n' 2>/dev/null <"/proc/$1/environ" | grep -qxF "$marker"; }
pid_of() { cat "$dir/run/$1.pid" 2>/dev/null || true; }

# Waits until none of the PIDs is alive, up to $1 seconds; returns 1 if some are.
wait_gone() {
  local limit_s="$1" pid left i
  shift
  for ((i = 0; i < limit_s * 10; i++)); do
    left=0
    for pid in "$@"; do alive "$pid" && left=1; done
    [ "$left" -eq 0 ] && return 0
    sleep 0.1
  done
  return 1
}

stop_pids() {
  local pids=("$@") pid
  [ ${#pids[@]} -gt 0 ] || return 0
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  wait_gone "$TERM_GRACE_S" "${pids[@]}" && return 0
  for pid in "${pids[@]}"; do alive "$pid" && { say "pid $pid ignored SIGTERM: SIGKILL"; kill -KILL "$pid" 2>/dev/null || true; }; done
  wait_gone "$TERM_GRACE_S" "${pids[@]}" || say "warning: still alive after SIGKILL: ${pids[*]}"
}

# Processes of this cluster besides the recorded daemons, left when slurmd died
# with jobs running: slurmstepd (slurmd gives it SLURM_CONF=ours) and the jobs'
# own processes (SLURM_CONF is ours and they are in a job). The caller's shell,
# which may export SLURM_CONF, is in no job and is not slurmstepd.
strays() {
  local f p
  # One grep over every environment (-z: NUL-separated entries, -x: whole entry).
  while IFS= read -r f; do
    p="${f#/proc/}"
    p="${p%/environ}"
    [ "$p" != "$$" ] && [ "$p" != "$BASHPID" ] || continue
    alive "$p" || continue
    if grep -qz '^SLURM_JOB_ID=' "$f" 2>/dev/null || [ "$(cat "/proc/$p/comm" 2>/dev/null)" = "slurmstepd" ]; then
      echo "$p"
    fi
  done < <(grep -lzxF "SLURM_CONF=$conf" /proc/[0-9]*/environ 2>/dev/null)
}

controller_up() { [ -f "$conf" ] && SLURM_CONF="$conf" timeout 5 scontrol ping >/dev/null 2>&1; }

cmd_down() {
  local i
  if controller_up; then
    SLURM_CONF="$conf" timeout 10 scancel --quiet --user="$(id -un)" 2>/dev/null || true
    local node_pid
    node_pid="$(pid_of slurmd)"
    # The jobs leave the queue only when slurmd is there to end them.
    for ((i = 0; i < CANCEL_WAIT_S * 10; i++)); do
      [ -n "$node_pid" ] && alive "$node_pid" || break
      [ -z "$(SLURM_CONF="$conf" timeout 5 squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.1
    done
  fi
  local name pid pids=()
  for name in "${DAEMONS[@]}"; do
    pid="$(pid_of "$name")"
    if [ -n "$pid" ] && alive "$pid" && ours "$pid"; then
      stop_pids "$pid"
    fi
    rm -f "$dir/run/$name.pid"
  done
  mapfile -t pids < <(strays)
  if [ ${#pids[@]} -gt 0 ]; then
    say "killing ${#pids[@]} leftover process(es) of this cluster (slurmstepd, job processes): ${pids[*]}"
    for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
    wait_gone "$TERM_GRACE_S" "${pids[@]}" || say "warning: still alive: ${pids[*]}"
  fi
  rm -f "$sock" "$sock.lock"
  say "down ($dir)"
}

cmd_status() {
  local name pid up=0
  for name in "${DAEMONS[@]}"; do
    pid="$(pid_of "$name")"
    if [ -n "$pid" ] && alive "$pid" && ours "$pid"; then
      echo "$name: running (pid $pid)"
    else
      echo "$name: not running"
      up=3
    fi
  done
  if controller_up; then
    echo "node: $(SLURM_CONF="$conf" sinfo -h -n localhost -o %t 2>/dev/null)"
    echo "jobs: $(SLURM_CONF="$conf" squeue -h -o %i 2>/dev/null | wc -l)"
    echo "export SLURM_CONF=$conf"
  else
    echo "controller: not answering"
    up=3
  fi
  return "$up"
}

write_conf() {
  local user mem_mb
  user="$(id -un)"
  mem_mb="$(awk '/^MemTotal:/ {print int($2 / 1024)}' /proc/meminfo)"
  cat >"$conf" <<EOF
# Written by scripts/slurm-local.sh for $dir: a single-node cluster for tests.
ClusterName=waco-local
SlurmctldHost=localhost
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$ctld_port
SlurmdPort=$node_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
ReturnToService=2
MailProg=/bin/true
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.daemon.pid
SlurmdPidFile=$dir/run/slurmd.daemon.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
NodeName=localhost CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
}

port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

# Starts "$@" detached (own session, no terminal), logging to log/$name.out,
# and records its PID.
start_daemon() {
  local name="$1"
  shift
  env "$marker" SLURM_CONF="$conf" setsid "$@" </dev/null >>"$dir/log/$name.out" 2>&1 &
  echo $! >"$dir/run/$name.pid"
}

fail_up() {
  say "up failed: $*"
  local f
  for f in "$dir"/log/*; do
    [ -s "$f" ] || continue
    echo "---- tail of $f" >&2
    tail -n 15 "$f" >&2
  done
  cmd_down
  exit 1
}

wait_until() {
  local what="$1" limit_s="$2" i
  shift 2
  for ((i = 0; i < limit_s * 10; i++)); do
    "$@" && return 0
    sleep 0.1
  done
  fail_up "$what not reached within ${limit_s} s (WACO_SLURM_WAIT_S)"
}

munge_ok() { munge -n -S "$sock" 2>/dev/null | unmunge -S "$sock" >/dev/null 2>&1; }
node_idle() { [ "$(SLURM_CONF="$conf" timeout 5 sinfo -h -n localhost -o %t 2>/dev/null)" = "idle" ]; }

cmd_up() {
  if cmd_status >/dev/null 2>&1; then
    say "already up ($dir)"
    echo "export SLURM_CONF=$conf"
    return 0
  fi
  cmd_down 2>/dev/null   # whatever a failed or killed `up` left behind
  local t0_ns p
  t0_ns="$(date +%s%N)"
  for p in "$ctld_port" "$node_port"; do
    port_free "$p" || die "port $p on 127.0.0.1 is in use (another cluster?): set WACO_SLURM_CTLD_PORT / WACO_SLURM_NODE_PORT"
  done
  [ ${#sock} -le "$SOCKET_PATH_MAX" ] || die "socket path $sock is longer than $SOCKET_PATH_MAX bytes: use a shorter DIR"
  for cmd in munged mungekey munge unmunge slurmctld slurmd scontrol sinfo squeue scancel sbatch; do
    command -v "$cmd" >/dev/null || die "$cmd not found: install slurm-wlm and munge (scripts/setup.sh installs scripts/deps.txt)"
  done
  rm -rf "$dir/state" "$dir/spool" "$dir/log" "$dir/munge"   # a fresh cluster: no jobs from a previous one
  mkdir -p "$dir/etc" "$dir/state" "$dir/spool" "$dir/log" "$dir/run" "$dir/munge"
  chmod 0700 "$dir/munge"   # munged refuses a key folder others can read
  chmod 0755 "$dir" "$dir/run"   # and a socket folder others cannot enter
  write_conf
  mungekey -c -k "$dir/munge/munge.key" >/dev/null 2>&1 || fail_up "mungekey could not write $dir/munge/munge.key"
  start_daemon munged munged -F --key-file="$dir/munge/munge.key" --socket="$sock" \
    --pid-file="$dir/run/munged.daemon.pid" --seed-file="$dir/munge/munge.seed"
  wait_until "munge credentials on $sock" "$wait_s" munge_ok
  start_daemon slurmctld slurmctld -D -f "$conf"
  start_daemon slurmd slurmd -D -N localhost -f "$conf"
  wait_until "scontrol ping" "$wait_s" controller_up
  wait_until "node localhost idle" "$wait_s" node_idle
  say "up in $(( ($(date +%s%N) - t0_ns) / 1000000 )) ms: $dir (ports $ctld_port/$node_port, $cpus CPUs)"
  echo "export SLURM_CONF=$conf"
}

"cmd_$action"
