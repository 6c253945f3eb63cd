#!/usr/bin/env bash
# End-to-end test of studies/slurm/run_array.sbatch on a real one-node Slurm cluster.
#
# As root: installs Debian's slurm-wlm and munge when missing, starts munged, slurmctld and
# slurmd on this host with a throw-away configuration in a temporary folder (own munge key,
# own socket, free ports, proctrack/linuxproc, task/none, no cgroups), then
#   1. runs studies/sweep_spring.json unsharded with `pushrod run`;
#   2. submits it as a job array of 3 shards plus the afterok merge job, exactly as
#      docs/studies.md says, waits, and compares report.json and evaluations.csv (cmp);
#   3. requeues one finished array task, submits the merge again, waits, compares again;
# and stops the daemons and removes the temporary folder on exit, whatever happened.
# It fails (exit 1) with the reason and the daemon's log tail when a daemon cannot start.
#
# Environment: PUSHROD (default ${CARGO_TARGET_DIR:-target}/release/pushrod, built with
# `cargo build --release` when missing), SLURM_E2E_TIMEOUT (seconds per wait, default 90),
# SLURM_E2E_KEEP=1 keeps the temporary folder.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD

# shellcheck source=scripts/lib.sh
source scripts/lib.sh
script_init slurm-e2e

[[ $(id -u) == 0 ]] || die "must run as root (the test cluster runs with SlurmUser=root)"

SPEC=studies/sweep_spring.json
N=3
TIMEOUT=${SLURM_E2E_TIMEOUT:-90}

# --- packages ----------------------------------------------------------------------------
need_install=0
for cmd in munged slurmctld slurmd sbatch; do
    command -v "$cmd" > /dev/null 2>&1 || need_install=1
done
if [[ $need_install == 1 ]]; then
    apt_install --no-daemons slurm-wlm munge
    for cmd in munged slurmctld slurmd sbatch squeue scontrol sinfo; do
        command -v "$cmd" > /dev/null 2>&1 || die "'$cmd' missing after installing slurm-wlm and munge"
    done
fi
log "$(slurmctld -V), $(munged --version 2>&1 | awk '{print $1; exit}')"

# --- pushrod -----------------------------------------------------------------------------
pushrod_binary
export PUSHROD # run_array.sbatch reads it; the docs' --export=ALL passes it on

# --- temporary cluster -------------------------------------------------------------------
T=$(mktemp -d /tmp/slurm-e2e.XXXXXX)
# munged wants its socket folder (and the folders above it) searchable by everyone.
chmod 755 "$T"
mkdir -p "$T/state" "$T/spool" "$T/munge" "$T/out" "$T/joblogs"
chmod 755 "$T/munge"

MUNGED_PID=""
stop_pids() { # stop_pids NAME=PID...: SIGTERM to all, wait up to 10 s, then SIGKILL
    local arg name pid i left
    for arg in "$@"; do
        pid=${arg#*=}
        [[ -n $pid ]] && kill "$pid" 2> /dev/null
    done
    for ((i = 0; i < 100; i++)); do
        left=0
        for arg in "$@"; do
            pid=${arg#*=}
            [[ -n $pid ]] && kill -0 "$pid" 2> /dev/null && left=1
        done
        ((left)) || break
        sleep 0.1
    done
    for arg in "$@"; do
        name=${arg%%=*} pid=${arg#*=}
        if [[ -n $pid ]] && kill -0 "$pid" 2> /dev/null; then
            log "$name ($pid) ignored SIGTERM; sending SIGKILL"
            kill -9 "$pid" 2> /dev/null
        elif [[ -n $pid ]]; then
            log "$name stopped"
        fi
    done
    return 0
}
pid_of() { [[ -s $1 ]] && cat "$1" || true; }
cleanup() {
    local rc=$?
    set +e
    if [[ $rc != 0 && -d $T ]]; then
        for f in "$T"/joblogs/*.out; do
            [[ -e $f ]] && { echo "--- ${f##*/}"; tail -n 20 "$f"; }
        done >&2
    fi
    if [[ -n ${SLURM_CONF:-} ]]; then
        local ctld slurmd_pid i
        if [[ -n ${JOBIDS:-} ]]; then
            # shellcheck disable=SC2086
            scancel $JOBIDS 2> /dev/null
            for ((i = 0; i < 50; i++)); do
                [[ -z $(squeue -h -t running,completing 2> /dev/null) ]] && break
                sleep 0.1
            done
        fi
        ctld=$(pid_of "$T/slurmctld.pid")
        slurmd_pid=$(pid_of "$T/slurmd.pid")
        stop_pids slurmd="$slurmd_pid" slurmctld="$ctld"
    fi
    stop_pids munged="$(pid_of "$T/munge/munged.pid")"
    # Job output files the docs' commands write into the project folder.
    for id in ${JOBIDS:-}; do
        rm -f "$ROOT"/slurm-"${id}"_*.out
    done
    if [[ ${SLURM_E2E_KEEP:-0} == 1 ]]; then
        echo "[slurm-e2e] kept $T" >&2
    else
        rm -rf "$T"
    fi
    if [[ $rc == 0 ]]; then
        log "PASS (daemons stopped)"
    else
        echo "[slurm-e2e] FAILED (exit $rc); daemons stopped" >&2
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# daemon_failed NAME LOG WHY: the reason, the log tail, exit 1.
daemon_failed() {
    {
        echo "[slurm-e2e] FAIL: $1 did not start: $3"
        echo "--- last lines of $2:"
        tail -n 25 "$2" 2> /dev/null || echo "(no log)"
    } >&2
    exit 1
}

# Two free TCP ports, so that a cluster left over elsewhere does not interfere.
port_free() { ! (: < "/dev/tcp/127.0.0.1/$1") 2> /dev/null; }
pick_port() {
    local p
    for ((i = 0; i < 100; i++)); do
        p=$((20000 + RANDOM % 40000))
        port_free "$p" && port_free "$((p + 1))" && { echo "$p"; return; }
    done
    die "no free TCP port pair found"
}
PORT=$(pick_port)

# munge: own key, socket, pid, log and seed files.
M=$T/munge
if command -v mungekey > /dev/null 2>&1; then
    mungekey --create --keyfile="$M/munge.key" --force
else
    dd if=/dev/urandom of="$M/munge.key" bs=1024 count=1 status=none
fi
chmod 600 "$M/munge.key"
munged --key-file="$M/munge.key" --socket="$M/munge.socket" --pid-file="$M/munged.pid" \
    --log-file="$M/munged.log" --seed-file="$M/munged.seed" > "$M/munged.stderr" 2>&1 ||
    daemon_failed munged "$M/munged.log" "munged exited with status $? at start: $(tail -n 3 "$M/munged.stderr")"
for ((i = 0; ; i++)); do
    munge -n -S "$M/munge.socket" 2> /dev/null | unmunge -S "$M/munge.socket" > /dev/null 2>&1 && break
    ((i < 50)) || daemon_failed munged "$M/munged.log" "no credential round trip through $M/munge.socket in 5 s"
    sleep 0.1
done
log "munged up ($M/munge.socket)"

HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(slurmd -C 2> /dev/null | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' | head -n 1)
[[ -n $MEM_MB ]] || MEM_MB=$(awk '/MemTotal/ {print int($2 / 1024); exit}' /proc/meminfo)
export SLURM_CONF=$T/slurm.conf
cat > "$SLURM_CONF" << EOF
# Throw-away one-node cluster of scripts/slurm-e2e.sh
ClusterName=pushrod-e2e
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire also delays a requeued job's restart (cred_expire + 1 s; default 120 s).
AuthInfo=socket=$M/munge.socket,cred_expire=10
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# A requeued job becomes eligible only later; then the scheduler must look again soon
# (by default every 60 s, backfill every 30 s).
SchedulerParameters=sched_interval=2,bf_interval=2
ReturnToService=2
MinJobAge=600
# Job output files (slurm-JOBID_TASK.out) go to the project folder: random ids keep two runs
# in one checkout apart.
FirstJobId=$((1000 + RANDOM * 1000))
InactiveLimit=0
KillWait=5
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=e2e Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -c > "$T/slurmctld.stderr" 2>&1 ||
    daemon_failed slurmctld "$T/slurmctld.log" "slurmctld exited with status $? at start: $(tail -n 3 "$T/slurmctld.stderr")"
for ((i = 0; ; i++)); do
    scontrol ping 2> /dev/null | grep -q 'is UP' && break
    if ((i >= 100)) || { ((i > 10)) && ! kill -0 "$(pid_of "$T/slurmctld.pid")" 2> /dev/null; }; then
        daemon_failed slurmctld "$T/slurmctld.log" "not answering 'scontrol ping' on port $PORT"
    fi
    sleep 0.1
done
log "slurmctld up ($HOST, port $PORT)"

slurmd -N "$HOST" > "$T/slurmd.stderr" 2>&1 ||
    daemon_failed slurmd "$T/slurmd.log" "slurmd exited with status $? at start: $(tail -n 3 "$T/slurmd.stderr")"
for ((i = 0; ; i++)); do
    state=$(sinfo -h -n "$HOST" -o %T 2> /dev/null || true)
    [[ $state == idle ]] && break
    if ((i >= 150)); then
        sinfo -R >&2 || true
        daemon_failed slurmd "$T/slurmd.log" "node $HOST is '${state:-unknown}', not idle, after 15 s"
    fi
    sleep 0.1
done
log "slurmd up: node $HOST idle, $CPUS CPUs, ${MEM_MB} MB"

# --- helpers -----------------------------------------------------------------------------
JOBIDS=""
# wait_jobs ID: wait until every job (array task) of ID has ended; fail unless all COMPLETED.
wait_jobs() {
    local id=$1 deadline=$(($(date +%s) + TIMEOUT)) rows
    while :; do
        rows=$(squeue -h -r -t all -j "$id" -o '%i %T %r' 2> /dev/null || true)
        [[ -n $rows ]] || rows="$id UNKNOWN squeue_shows_nothing"
        if ! grep -qvE ' (COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED) ' <<< "$rows"; then
            break
        fi
        if grep -qE ' PENDING (PartitionConfig|DependencyNeverSatisfied|BadConstraints|PartitionNodeLimit|InvalidAccount)$' <<< "$rows"; then
            echo "$rows" >&2
            scontrol show job "$id" >&2 || true
            die "job $id can never run (state and reason above)"
        fi
        if (($(date +%s) >= deadline)); then
            echo "$rows" >&2
            scontrol show job "$id" >&2 || true
            tail -n 15 "$T/slurmctld.log" "$T/slurmd.log" >&2 || true
            die "job $id not finished after ${TIMEOUT}s (state and reason above)"
        fi
        sleep 0.25
    done
    for f in "$ROOT"/slurm-"${id}"_*.out; do
        [[ -e $f ]] && cp "$f" "$T/joblogs/"
    done
    if grep -qv ' COMPLETED ' <<< "$rows"; then
        echo "$rows" >&2
        scontrol show job "$id" >&2 || true
        die "job $id did not complete"
    fi
    log "job $id done: $(awk '{print $1 "=" $2}' <<< "$rows" | tr '\n' ' ')"
}
same_outputs() { # same_outputs WHEN
    local f
    for f in report.json evaluations.csv; do
        cmp "$T/out/unsharded/$f" "$T/out/sharded/$f" ||
            die "$1: $f of the Slurm run differs from the unsharded run"
    done
    log "$1: report.json and evaluations.csv byte-identical to the unsharded run"
}

# --- the test ----------------------------------------------------------------------------
"$PUSHROD" run "$SPEC" --out "$T/out/unsharded" --quiet
log "unsharded run done ($T/out/unsharded)"

# The commands of docs/studies.md (Slurm), with SPEC, OUT and N filled in.
OUT=$T/out/sharded
JOBID=$(sbatch --parsable --array=0-$((N - 1)) \
    --export=ALL,SPEC=$SPEC,OUT=$OUT,SHARDS=$N \
    studies/slurm/run_array.sbatch)
JOBIDS="$JOBIDS $JOBID"
SUBMITTED=$(sbatch --dependency=afterok:$JOBID --export=ALL,MERGE=1,OUT=$OUT \
    studies/slurm/run_array.sbatch)
MERGEID=${SUBMITTED##* } # "Submitted batch job ID"
[[ $MERGEID =~ ^[0-9]+$ ]] || die "unexpected sbatch output: $SUBMITTED"
JOBIDS="$JOBIDS $MERGEID"
log "submitted array $JOBID (0-$((N - 1))) and merge $MERGEID (afterok:$JOBID)"
wait_jobs "$JOBID"
wait_jobs "$MERGEID"
cat "$T/joblogs/slurm-${MERGEID}"_*.out 2> /dev/null | grep -q "merged $N shards" ||
    die "the output of merge job $MERGEID does not say 'merged $N shards'"
same_outputs "array + merge"

# Requeue a finished array task; it must succeed again, and so must a second merge.
scontrol requeue "${JOBID}_1"
log "requeued ${JOBID}_1"
FORCE=0
if "$PUSHROD" merge --help | grep -q -- '--force'; then
    FORCE=1 # pushrod merge refuses to overwrite a merged folder without --force
fi
MERGEID2=$(sbatch --parsable --dependency=afterok:$JOBID \
    --export=ALL,MERGE=1,OUT=$OUT,FORCE=$FORCE studies/slurm/run_array.sbatch)
JOBIDS="$JOBIDS $MERGEID2"
log "submitted second merge $MERGEID2 (afterok:$JOBID, FORCE=$FORCE)"
wait_jobs "$JOBID"
restarts=$(scontrol show job "${JOBID}_1" | sed -n 's/.*Restarts=\([0-9]*\).*/\1/p' | head -n 1)
[[ ${restarts:-0} -ge 1 ]] || die "array task ${JOBID}_1 shows Restarts=${restarts:-?}: the requeue did not happen"
wait_jobs "$MERGEID2"
same_outputs "after requeue + second merge"
log "total $(($(date +%s) - SCRIPT_START)) s"
