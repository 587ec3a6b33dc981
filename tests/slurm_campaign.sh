#!/usr/bin/env bash
# The Slurm path of `sag campaign` for real: starts a private one-node Slurm on this machine (its own munged,
# key and socket, slurmctld and slurmd on free ports, every state, spool, pid and log file in a temporary
# folder), submits scripts/slurm/campaign.sbatch as a 2-task job array (a 4-trial campaign of `stand`, shard I/2
# per task, the real sag binary), merges the two shards with `sag campaign-merge`, runs the same campaign
# locally (`sag campaign --jobs 2`) and checks that both campaign.json hold the same results (campaign id,
# seeds, drawn values, exit codes, success flags, every metric value, the statistics; not the wall times,
# hosts or paths).
#
# Usage: bash tests/slurm_campaign.sh [SAG_BINARY]   (default: build/sag of this repository)
# Exit code: 0 passed, 1 failed, 77 skipped (Slurm cannot start here: not root, a package missing, a daemon
# that does not come up; the reason is printed on a `SKIP:` line). CTest registers it with SKIP_RETURN_CODE 77.
# Needs root (slurmd runs the job as its submitter and SlurmUser=root) and Debian's slurm-wlm and munge
# (scripts/install-deps.sh). SAG_SLURM_TEST_KEEP=1 keeps the temporary folder (its path is printed).
# The daemons are always stopped by their pid files at exit, and the folder removed.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
sag=${1:-$root/build/sag}
sbatch_script=$root/scripts/slurm/campaign.sbatch
t_start=$SECONDS

skip() {
  echo "SKIP: Slurm campaign test not run: $*" >&2
  exit 77
}
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
log() { echo "[slurm-test +$((SECONDS - t_start)) s] $*"; }

# --- What Slurm needs here (a skip, with the reason, when it is missing) --------------------------------------
[ -x "$sag" ] || fail "no sag binary at $sag (build it, or pass its path)"
[ -f "$sbatch_script" ] || fail "no $sbatch_script"
[ "$(id -u)" = 0 ] || skip "needs root (slurmd and SlurmUser=root; running as $(id -un))"
missing=()
for b in munged slurmctld slurmd sbatch sinfo squeue scancel scontrol python3; do
  command -v "$b" >/dev/null 2>&1 || missing+=("$b")
done
[ ${#missing[@]} -eq 0 ] ||
  skip "missing ${missing[*]} (apt-get install slurm-wlm munge python3, or bash scripts/install-deps.sh)"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/sag-slurm.XXXXXX")
munge_sock_dir=$tmp/munge-socket
munge_dir=$tmp/munge
job_id=""

pid_alive() {  # pid_alive PIDFILE NAME: the pid in PIDFILE is a running NAME (not a zombie)
  local pid st
  [ -s "$1" ] || return 1
  pid=$(cat "$1" 2>/dev/null) || return 1
  [ -n "$pid" ] && [ "$(ps -p "$pid" -o comm= 2>/dev/null)" = "$2" ] || return 1
  st=$(ps -p "$pid" -o stat= 2>/dev/null) || return 1
  [ -n "$st" ] && [ "${st#Z}" = "$st" ]
}
stop_by_pid_file() {  # stop_by_pid_file PIDFILE NAME: TERM, then KILL after 15 s
  local pidfile=$1 name=$2 pid
  pid_alive "$pidfile" "$name" || return 0
  pid=$(cat "$pidfile")
  kill "$pid" 2>/dev/null || true
  for _ in $(seq 150); do
    pid_alive "$pidfile" "$name" || return 0
    sleep 0.1
  done
  echo "slurm-test: $name (pid $pid) still running after 15 s: SIGKILL" >&2
  kill -9 "$pid" 2>/dev/null || true
}
show_logs() {
  local f
  for f in "$tmp"/log/*.log "$munge_dir"/munged.log; do
    [ -f "$f" ] || continue
    echo "--- tail of $f" >&2
    tail -n 20 "$f" >&2
  done
}
cleanup() {
  local rc=$?
  set +e
  if [ -n "$job_id" ] && pid_alive "$tmp/slurmctld.pid" slurmctld; then
    scancel "$job_id" 2>/dev/null
    for _ in $(seq 30); do
      [ -z "$(squeue -h -j "$job_id" 2>/dev/null)" ] && break
      sleep 1
    done
  fi
  stop_by_pid_file "$tmp/slurmd.pid" slurmd
  stop_by_pid_file "$tmp/slurmctld.pid" slurmctld
  stop_by_pid_file "$munge_dir/munged.pid" munged
  echo "slurm-test: stopped slurmd, slurmctld and munged (${SECONDS} s)" >&2
  if [ "${SAG_SLURM_TEST_KEEP:-0}" = 1 ]; then
    echo "slurm-test: kept $tmp" >&2
  else
    rm -rf "$tmp"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# --- A private munged: its own key, socket, pid, log and seed files ------------------------------------------
# munged wants its socket folder (and the folders above it) executable by all, and its key readable by its
# user only.
chmod 755 "$tmp"
mkdir -m 755 "$munge_sock_dir"
mkdir -m 700 "$munge_dir" "$tmp/state" "$tmp/spool" "$tmp/log"
if command -v mungekey >/dev/null 2>&1; then
  mungekey --create --bits=1024 --keyfile="$munge_dir/munge.key"
else
  dd if=/dev/urandom of="$munge_dir/munge.key" bs=128 count=1 status=none
fi
chmod 600 "$munge_dir/munge.key"
munge_sock=$munge_sock_dir/munge.socket
munged --key-file="$munge_dir/munge.key" --socket="$munge_sock" --pid-file="$munge_dir/munged.pid" \
  --log-file="$munge_dir/munged.log" --seed-file="$munge_dir/munged.seed" ||
  { show_logs; skip "munged did not start"; }
for _ in $(seq 50); do [ -S "$munge_sock" ] && break; sleep 0.1; done
[ -S "$munge_sock" ] || { show_logs; skip "munged did not create its socket $munge_sock"; }

# --- A one-node slurm.conf, on two free ports -----------------------------------------------------------------
read -r ctld_port slurmd_port < <(python3 -c '
import socket
ss = [socket.socket() for _ in range(2)]
for s in ss: s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in ss])')
[ -n "${slurmd_port:-}" ] || skip "no free TCP ports for slurmctld and slurmd"
node=$(hostname -s)
cpus=$(nproc)
conf=$tmp/slurm.conf
cat >"$conf" <<EOF
# sag's Slurm campaign test (tests/slurm_campaign.sh): one node, everything under $tmp
ClusterName=sagtest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$munge_sock
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$conf

# --- slurmctld and slurmd (daemon mode), then wait until the node is idle --------------------------------------
slurmctld -f "$conf" || { show_logs; skip "slurmctld did not start"; }
slurmd -f "$conf" -N "$node" || { show_logs; skip "slurmd did not start"; }
state=""
for _ in $(seq 60); do
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 1
done
[ "$state" = idle ] || { show_logs; skip "node $node not idle after 60 s (sinfo: '${state}')"; }
log "Slurm up: node $node ($cpus CPUs) idle, slurmctld port $ctld_port, slurmd port $slurmd_port, in $tmp"

# --- From here on, Slurm runs: every problem is a failure ------------------------------------------------------
trials=4
campaign=(stand --trials "$trials" --duration 0.5
  --randomize 'robot.base_position[2]=0.48:0.52' --randomize 'objects.stool_position[1]=-0.4:-0.2')

out=$tmp/slurm-campaign
job_id=$(sbatch --parsable --array=0-1 --cpus-per-task=1 --time=10 --chdir="$tmp" \
  --output="$tmp/log/job-%A_%a.out" --export=ALL,SAG="$sag" "$sbatch_script" "$out" "${campaign[@]}") ||
  fail "sbatch refused the job array"
job_id=${job_id%%;*}
log "submitted job array $job_id (tasks 0-1, one shard of 2 each)"
# Bounded wait: the array's tasks have left the queue (the trials take a few seconds each).
deadline=$((SECONDS + 300))
while [ -n "$(squeue -h -j "$job_id" 2>/dev/null)" ]; do
  [ $SECONDS -lt $deadline ] || { show_logs; fail "job array $job_id not done after 300 s"; }
  sleep 1
done
log "job array $job_id done"
# Each task's end state and exit code (slurmctld keeps finished jobs for MinJobAge, 300 s).
states=$(scontrol -o show job "$job_id" | grep -o 'JobState=[A-Z_]* .*ExitCode=[0-9:]*' |
  sed -E 's/JobState=([A-Z_]+) .*ExitCode=([0-9:]+)/\1 \2/' | sort | uniq -c | sed 's/^ *//')
echo "array task states (count, state, exit code): $states"
[ "$states" = "2 COMPLETED 0:0" ] || { show_logs; fail "the array tasks did not all complete with exit code 0"; }
for task in 0 1; do
  f=$tmp/log/job-${job_id}_$task.out
  [ -f "$f" ] || { show_logs; fail "no output of array task $task ($f)"; }
  echo "--- array task $task:"
  cat "$f"
  grep -q "shard $task/2 of stand" "$f" || fail "array task $task did not run shard $task/2"
  [ -f "$out/shard-$task/campaign.json" ] || fail "array task $task wrote no $out/shard-$task/campaign.json"
done
"$sag" campaign-merge "$out/shard-0" "$out/shard-1" --out "$out" || fail "sag campaign-merge failed"

local_out=$tmp/local-campaign
"$sag" campaign "${campaign[@]}" --jobs 2 --out "$local_out" || fail "the local sag campaign failed"
log "local campaign done"

python3 - "$out/campaign.json" "$local_out/campaign.json" "$trials" <<'EOF' || fail "the Slurm and the local campaign differ"
import json, sys
slurm, local = (json.load(open(p)) for p in sys.argv[1:3])
n = int(sys.argv[3])
problems = []
def same(what, a, b):
    if a != b:
        problems.append(f"{what}: Slurm {json.dumps(a)} != local {json.dumps(b)}")
# The results, not the wall times, jobs, hosts, paths or command lines.
for k in ["campaign_id", "scenario", "n_trials", "seed", "seeds", "randomize", "sets", "completed_trials",
          "successes", "success_rate", "success_rate_ci95", "metrics", "failure_reasons"]:
    same(k, slurm.get(k), local.get(k))
if slurm.get("shard") is not None or len(slurm.get("merged_from") or []) != 2:
    problems.append(f"not a merge of 2 shards: shard {slurm.get('shard')}, merged_from {slurm.get('merged_from')}")
if len(slurm["trials"]) != n or len(local["trials"]) != n:
    problems.append(f"trials: {len(slurm['trials'])} (Slurm), {len(local['trials'])} (local), expected {n}")
for s, l in zip(slurm["trials"], local["trials"]):
    for k in ["index", "seed", "values", "exit_code", "success", "failure", "sim_time_s", "metrics"]:
        same(f"trial {l['index']} {k}", s.get(k), l.get(k))
    if not l.get("metrics"):
        problems.append(f"trial {l['index']}: no metrics")
# Both the same is not enough: the trials ran and stood.
if local.get("successes") != n:
    problems.append(f"local: {local.get('successes')} of {n} trials succeeded (stand should)")
if problems:
    print("\n".join(problems))
    sys.exit(1)
m = slurm["metrics"]
print(f"same results: {n} trials, seeds {slurm['seeds']}, {slurm['successes']} succeeded, {len(m)} metrics "
      f"(e.g. final_base_height_m mean {m['final_base_height_m']['mean']!r}), campaign {slurm['campaign_id']}")
EOF
log "PASS: the Slurm job array and the local run give the same campaign"
