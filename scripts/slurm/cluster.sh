#!/usr/bin/env bash
# A real single-node Slurm cluster on this machine, for tests and small runs:
#
#   scripts/slurm/cluster.sh start  STATE_DIR   # munged, slurmctld, slurmd; waits until the node is idle
#   scripts/slurm/cluster.sh status STATE_DIR   # each daemon alive or not, and sinfo; exit 3 if not all up
#   scripts/slurm/cluster.sh stop   STATE_DIR   # cancels the jobs, stops exactly the daemons start started
#
# Run as root (slurmd and munged's user switch need it), after scripts/setup.sh
# installed slurm-wlm and munge. Nothing is read from or written to /etc or /run:
# everything lives in STATE_DIR (made if missing), and clients find the cluster
# through SLURM_CONF:
#   STATE_DIR/slurm.conf         the generated configuration (ports chosen free, from 6817 up)
#   STATE_DIR/env                `export SLURM_CONF=…`; `. STATE_DIR/env` before sbatch, squeue, …
#   STATE_DIR/pids               one line per daemon started: name, pid, start time (/proc/PID/stat field 22)
#   STATE_DIR/munge/             munge.socket (AuthInfo=socket=…); private/ holds the key, seed and log
#   STATE_DIR/spool/, log/       slurmctld's state, slurmd's spool, the daemons' logs
# stop kills only the pids in STATE_DIR/pids whose start time still matches (so
# never a reused pid, never by name), waits for them to exit, and is safe to call
# twice. start on a STATE_DIR whose daemons all still run says so and exits 0; if
# only some run (a crashed run), it stops those and starts afresh.
# START_TIMEOUT (seconds, default 30) bounds each wait for a daemon to come up.
# WATCH_PID=PID (optional): start also leaves a watchdog that runs stop once process
# PID has ended, so that a killed test leaves no daemon behind (the test passes its own).
set -euo pipefail

say() { printf 'cluster: %s\n' "$*"; }
die() { printf 'cluster: error: %s\n' "$*" >&2; exit 1; }

usage="usage: cluster.sh start|stop|status STATE_DIR"
[ $# -eq 2 ] || { echo "$usage" >&2; exit 2; }
cmd=$1
case "$cmd" in start|stop|status) ;; *) echo "$usage" >&2; exit 2 ;; esac
[ "$(id -u)" -eq 0 ] || die "must run as root (slurmd and munged need it)"
mkdir -p "$2"
S=$(cd "$2" && pwd -P)
PIDS="$S/pids"
export SLURM_CONF="$S/slurm.conf"
START_TIMEOUT=${START_TIMEOUT:-30}
HOST=$(hostname -s)

# The start time of process $1 (clock ticks since boot), empty if it is gone or a zombie.
start_time() {
  local stat
  stat=$(cat "/proc/$1/stat" 2>/dev/null) || return 0
  stat=${stat##*) }
  # shellcheck disable=SC2086  # word splitting into the fields is the point
  set -- $stat
  [ "$1" = Z ] || printf '%s' "${20}"
}

# alive NAME: the recorded daemon NAME still runs (same pid, same start time).
alive() {
  local name pid st
  [ -f "$PIDS" ] || return 1
  while read -r name pid st; do
    if [ "$name" = "$1" ]; then
      [ -n "$st" ] && [ "$(start_time "$pid")" = "$st" ] && return 0
      return 1
    fi
  done <"$PIDS"
  return 1
}

pid_of() { awk -v n="$1" '$1 == n { print $2 }' "$PIDS" 2>/dev/null; }

# record NAME PID: appends the daemon to STATE_DIR/pids.
record() {
  local st
  st=$(start_time "$2")
  printf '%s %s %s\n' "$1" "$2" "${st:-gone}" >>"$PIDS"
}

# last_log FILE: its last lines, indented, for an error message.
last_log() {
  if [ -s "$1" ]; then
    echo "  last lines of $1:"
    tail -n 8 "$1" | sed 's/^/    /'
  fi >&2
}

# last_logs NAME LOG: the tails of the daemon's stdout/stderr and of its log.
last_logs() {
  last_log "$S/log/$1.out"
  [ "$2" = "$S/log/$1.out" ] || last_log "$2"
}

# stop_daemon NAME: SIGTERM, up to 10 s, then SIGKILL, up to 5 s.
stop_daemon() {
  local name=$1 pid i
  alive "$name" || return 0
  pid=$(pid_of "$name")
  say "stopping $name (pid $pid)"
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do alive "$name" || return 0; sleep 0.1; done
  say "$name (pid $pid) still runs after 10 s; sending SIGKILL"
  kill -KILL "$pid" 2>/dev/null || true
  for ((i = 0; i < 50; i++)); do alive "$name" || return 0; sleep 0.1; done
  die "$name (pid $pid) did not exit after SIGKILL"
}

stop_all() {
  [ -f "$PIDS" ] || { say "nothing recorded in $PIDS; no cluster of $S runs"; return 0; }
  if alive slurmctld && alive munged; then
    # Jobs first, so that no slurmstepd or job process outlives the cluster.
    local jobs i
    jobs=$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ') || jobs=""
    if [ -n "${jobs// /}" ]; then
      say "cancelling jobs $jobs"
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for ((i = 0; i < 150; i++)); do
        [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break
        sleep 0.1
      done
    fi
  fi
  [ "$(pid_of watchdog)" = $$ ] || stop_daemon watchdog
  stop_daemon slurmd
  stop_daemon slurmctld
  stop_daemon munged
  rm -f "$PIDS"
  say "stopped"
}

# wait_for NAME WHAT LOG CHECK...: polls CHECK every 0.2 s while the daemon NAME
# runs, for at most START_TIMEOUT seconds; on failure stops everything and exits 1.
wait_for() {
  local name=$1 what=$2 log=$3 i
  shift 3
  for ((i = 0; i < START_TIMEOUT * 5; i++)); do
    if "$@" >/dev/null 2>&1; then return 0; fi
    if ! alive "$name"; then
      printf 'cluster: error: %s exited before %s\n' "$name" "$what" >&2
      last_logs "$name" "$log"
      stop_all >&2
      exit 1
    fi
    sleep 0.2
  done
  printf 'cluster: error: %s: no %s after %s s\n' "$name" "$what" "$START_TIMEOUT" >&2
  last_logs "$name" "$log"
  stop_all >&2
  exit 1
}

# port_free PORT: no TCP socket listens on PORT (from /proc/net/tcp{,6}, state 0A).
port_free() {
  local hex
  hex=$(printf '%04X' "$1")
  ! awk -v p=":$hex" '$4 == "0A" && substr($2, length($2) - 4) == p { found = 1 } END { exit !found }' \
    /proc/net/tcp /proc/net/tcp6 2>/dev/null
}

munge_ok() { munge -n -S "$S/munge/munge.socket" | unmunge -S "$S/munge/munge.socket"; }
node_idle() { [ "$(sinfo -h -n "$HOST" -o %T 2>/dev/null)" = idle ]; }

write_conf() {
  local ctld_port=$1 slurmd_port=$2
  : >"$S/plugstack.conf"
  cat >"$SLURM_CONF.tmp" <<EOF
# Generated by scripts/slurm/cluster.sh start $S; rewritten on every start.
ClusterName=dexgrasp
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$S/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
PlugStackConfig=$S/plugstack.conf
StateSaveLocation=$S/spool/slurmctld
SlurmdSpoolDir=$S/spool/slurmd
SlurmctldPidFile=$S/spool/slurmctld.pid
SlurmdPidFile=$S/spool/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
ReturnToService=2
KillWait=5
# A test cluster: schedule at once rather than batching (the default waits up to 3 s).
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
InactiveLimit=0
MailProg=/bin/true
# Cores only are consumable (CR_Core), so the node needs no RealMemory.
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=main Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
  mv "$SLURM_CONF.tmp" "$SLURM_CONF"
  printf 'export SLURM_CONF=%q\n' "$SLURM_CONF" >"$S/env"
}

start_all() {
  local tool
  for tool in munged munge unmunge slurmctld slurmd sinfo squeue scancel setpriv; do
    command -v "$tool" >/dev/null || die "$tool not found; run scripts/setup.sh (installs slurm-wlm and munge)"
  done
  id munge >/dev/null 2>&1 || die "no user munge; run scripts/setup.sh (installs munge)"

  if [ -f "$PIDS" ]; then
    if alive munged && alive slurmctld && alive slurmd && node_idle; then
      say "already running ($(awk '{ printf "%s %s ", $1, $2 }' "$PIDS")); SLURM_CONF=$SLURM_CONF"
      return 0
    fi
    say "a previous start of $S left part of a cluster; stopping what it recorded"
    stop_all
  fi

  local t0=$SECONDS pid ctld_port=6817
  while ! port_free "$ctld_port" || ! port_free $((ctld_port + 1)); do
    ctld_port=$((ctld_port + 2))
    [ "$ctld_port" -lt 6917 ] || die "no two free ports from 6817 to 6917 (other slurm daemons?)"
  done
  [ "$ctld_port" -eq 6817 ] || say "ports 6817-6818 are taken (another cluster?); using $ctld_port-$((ctld_port + 1))"

  chmod 755 "$S"
  local a=$S
  while [ "$a" != / ]; do
    [ "$(stat -c %A "$a" | cut -c10)" != - ] || die "user munge cannot enter $a (mode $(stat -c %a "$a")); choose a STATE_DIR under /tmp"
    a=$(dirname "$a")
  done
  mkdir -p "$S/log" "$S/spool/slurmctld" "$S/spool/slurmd"
  # munged checks its files' owners and modes: the socket's folder must be
  # searchable by all, the key's private to munge.
  mkdir -p "$S/munge/private"
  chown munge:munge "$S/munge" "$S/munge/private"
  chmod 755 "$S/munge"
  chmod 700 "$S/munge/private"
  local key="$S/munge/private/munge.key"
  if [ ! -s "$key" ]; then
    say "generating the munge key $key"
    (umask 077 && dd if=/dev/urandom bs=1 count=1024 of="$key" status=none)
  fi
  chown munge:munge "$key"
  chmod 400 "$key"
  write_conf "$ctld_port" $((ctld_port + 1))
  : >"$PIDS"

  say "starting munged as user munge (socket $S/munge/munge.socket)"
  setpriv --reuid=munge --regid=munge --init-groups /usr/sbin/munged --foreground \
    --socket="$S/munge/munge.socket" --key-file="$key" --pid-file="$S/munge/munged.pid" \
    --seed-file="$S/munge/private/munged.seed" --log-file="$S/munge/private/munged.log" \
    </dev/null >"$S/log/munged.out" 2>&1 &
  pid=$!
  record munged "$pid"
  wait_for munged "credential (munge -n | unmunge)" "$S/log/munged.out" munge_ok

  say "starting slurmctld (port $ctld_port, SLURM_CONF=$SLURM_CONF)"
  slurmctld -D -f "$SLURM_CONF" </dev/null >"$S/log/slurmctld.out" 2>&1 &
  pid=$!
  record slurmctld "$pid"
  wait_for slurmctld "answer to scontrol ping" "$S/log/slurmctld.log" \
    bash -c 'scontrol ping | grep -q "is UP"'

  say "starting slurmd (node $HOST, port $((ctld_port + 1)))"
  slurmd -D -f "$SLURM_CONF" </dev/null >"$S/log/slurmd.out" 2>&1 &
  pid=$!
  record slurmd "$pid"
  wait_for slurmd "idle node $HOST in sinfo" "$S/log/slurmd.log" node_idle

  if [ -n "${WATCH_PID:-}" ]; then
    local wst
    wst=$(start_time "$WATCH_PID")
    [ -n "$wst" ] || { stop_all >&2; die "WATCH_PID=$WATCH_PID does not run"; }
    # Polls once a second; when the watched process is gone, becomes `stop` (same pid,
    # which stop_all then leaves alone).
    (
      while [ "$(start_time "$WATCH_PID")" = "$wst" ]; do sleep 1; done
      exec bash "$0" stop "$S"
    ) </dev/null >"$S/log/watchdog.out" 2>&1 &
    record watchdog $!
    say "watchdog (pid $!) stops the cluster when process $WATCH_PID ends"
  fi
  say "up in $((SECONDS - t0)) s: node $HOST idle with $(nproc) CPUs; . $S/env (SLURM_CONF=$SLURM_CONF)"
}

status_all() {
  local name ok=0
  for name in munged slurmctld slurmd; do
    if alive "$name"; then
      say "$name runs (pid $(pid_of "$name"))"
    else
      say "$name does not run"
      ok=3
    fi
  done
  if alive watchdog; then say "watchdog runs (pid $(pid_of watchdog))"; fi
  if alive slurmctld && alive munged; then sinfo || ok=3; fi
  return "$ok"
}

case "$cmd" in
  start) start_all ;;
  stop) stop_all ;;
  status) status_all ;;
esac
