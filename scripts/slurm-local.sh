#!/usr/bin/env bash
# A one-node SLURM cluster on this machine, for trying `--cluster slurm:N` and for `make test-slurm`.
#
#   scripts/slurm-local.sh up      install slurm + munge if missing (root), write a one-node
#                                  configuration, start munged (unless one runs), slurmctld and
#                                  slurmd, wait until `sinfo` shows the node idle
#   scripts/slurm-local.sh down    stop exactly the daemons `up` started (by their recorded pids)
#   scripts/slurm-local.sh env     print the exports the SLURM commands and `--cluster slurm:N`
#                                  need here (SLURM_CONF; Dask on the loopback interface)
#
# Everything lives under $SLURM_LOCAL_DIR (default /tmp/slurm-local): slurm.conf, state, spool,
# logs and the pids of what `up` started. Nothing is written under /etc/slurm: the SLURM
# commands find the configuration through SLURM_CONF (`eval "$(scripts/slurm-local.sh env)"`).
# The same line puts Dask's scheduler and workers on the loopback interface (127.0.0.1).
# All addresses are 127.0.0.1; the node has this machine's CPUs and memory (`slurmd -C`).
set -euo pipefail

DIR=${SLURM_LOCAL_DIR:-/tmp/slurm-local}
CONF=$DIR/slurm.conf
export SLURM_CONF=$CONF
WAIT_S=${SLURM_LOCAL_WAIT_S:-60}

say() { echo "slurm-local: $*" >&2; }
die() { say "$*"; exit 1; }

install_missing() {
    local missing=()
    for cmd in munged slurmctld slurmd sinfo sbatch; do
        command -v "$cmd" >/dev/null || missing+=("$cmd")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    [ "$(id -u)" -eq 0 ] || die "missing ${missing[*]}: run as root to install slurm-wlm and munge"
    command -v apt-get >/dev/null || die "missing ${missing[*]} and no apt-get: install SLURM and munge"
    say "installing slurm-wlm and munge (missing: ${missing[*]})"
    # Keep the packages' own service starts off: this script starts the daemons itself.
    local policy=/usr/sbin/policy-rc.d own_policy=0
    if [ ! -e $policy ]; then
        printf '#!/bin/sh\nexit 101\n' > $policy && chmod +x $policy && own_policy=1
    fi
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >"$DIR/apt.log" 2>&1 \
        || { [ $own_policy -eq 1 ] && rm -f $policy; die "apt-get install failed, see $DIR/apt.log"; }
    [ $own_policy -eq 1 ] && rm -f $policy
    return 0
}

write_conf() {
    local host cpus mem line
    host=$(hostname -s)
    line=$(slurmd -C | head -1)                      # NodeName=... CPUs=2 ... RealMemory=24000
    cpus=$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$line")
    mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$line")
    [ -n "$cpus" ] && [ -n "$mem" ] || die "could not read CPUs and RealMemory from: $line"
    mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log"
    cat > "$CONF" <<EOF
# One-node SLURM cluster written by scripts/slurm-local.sh; everything on 127.0.0.1.
ClusterName=local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=6817
SlurmdPort=6818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
KillWait=30
InactiveLimit=0
MinJobAge=300
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    say "wrote $CONF (node $host: $cpus CPUs, $mem MB)"
}

munge_ok() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }

start_munge() {
    if munge_ok; then
        say "munged already runs (not started here, left alone)"
        return 0
    fi
    [ -s /etc/munge/munge.key ] || die "no /etc/munge/munge.key (create it: mungekey, as root)"
    mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null || true
    # As the munge user when it exists, as the package's service does.
    # munged forks into the background; its pid file must be where the munge user may write.
    local pidfile=/run/munge/munged.slurm-local.pid
    if id munge >/dev/null 2>&1; then
        runuser -u munge -- munged --pid-file="$pidfile" >"$DIR/log/munged.out" 2>&1
    else
        munged --force --pid-file="$pidfile" >"$DIR/log/munged.out" 2>&1
    fi
    for _ in $(seq 50); do munge_ok && [ -s "$pidfile" ] && break; sleep 0.1; done
    munge_ok || die "munged did not start: $(cat "$DIR/log/munged.out")"
    cp "$pidfile" "$DIR/started.munged"
    say "started munged (pid $(cat "$pidfile"))"
}

start_daemon() {  # name, then its command; records the pid in $DIR/started.NAME
    local name=$1; shift
    "$@" >"$DIR/log/$name.out" 2>&1 &
    echo $! > "$DIR/started.$name"
    say "started $name (pid $!)"
}

up() {
    mkdir -p "$DIR"
    for f in "$DIR"/started.*; do
        [ -e "$f" ] && kill -0 "$(cat "$f")" 2>/dev/null && die "already up ($f); run down first"
    done
    rm -f "$DIR"/started.*
    install_missing
    write_conf
    start_munge
    # -D: stay in the foreground (this script keeps their pids); -i: ignore a stale state.
    start_daemon slurmctld slurmctld -D -i -f "$CONF"
    start_daemon slurmd slurmd -D -f "$CONF"
    local host state=""
    host=$(hostname -s)
    for _ in $(seq $((WAIT_S * 2))); do
        state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
        [ "$state" = idle ] && break
        for name in slurmctld slurmd; do
            kill -0 "$(cat "$DIR/started.$name")" 2>/dev/null \
                || die "$name exited: $(tail -5 "$DIR/log/$name.out" "$DIR/log/$name.log" 2>/dev/null)"
        done
        sleep 0.5
    done
    [ "$state" = idle ] || die "node $host is '${state:-unknown}', not idle, after ${WAIT_S} s; see $DIR/log"
    sinfo
    say "up; now: eval \"\$($0 env)\""
}

down() {
    local stopped=0
    # Jobs first, so no job step outlives its slurmd.
    if [ -e "$DIR/started.slurmctld" ] && kill -0 "$(cat "$DIR/started.slurmctld")" 2>/dev/null; then
        scancel --full --quiet --partition=local 2>/dev/null || true
    fi
    for name in slurmd slurmctld munged; do
        local f=$DIR/started.$name pid
        [ -e "$f" ] || continue
        pid=$(cat "$f")
        if kill -0 "$pid" 2>/dev/null; then
            kill -TERM "$pid"
            for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
            kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
            say "stopped $name (pid $pid)"
            stopped=$((stopped + 1))
        fi
        rm -f "$f"
    done
    [ $stopped -gt 0 ] || say "nothing of ours was running"
}

case "${1:-}" in
    up) up ;;
    down) down ;;
    env) echo "export SLURM_CONF=$CONF DASK_JOBQUEUE__SLURM__INTERFACE=lo" ;;
    *) echo "usage: $0 up|down|env" >&2; exit 2 ;;
esac
