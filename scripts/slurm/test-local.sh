#!/usr/bin/env bash
# A real one-node Slurm test of scripts/slurm/sweep-array.sbatch (README "Running on a Slurm
# cluster"). As root on Debian: installs slurm-wlm and munge with apt-get if absent, writes a
# one-node slurm.conf (localhost, this machine's CPUs and memory, no cgroups, no accounting) in a
# temporary folder, starts munged, slurmctld and slurmd, submits the sbatch array (2 tasks) for a
# small experiment with trainings and the dependent merge job (--dependency=afterok), waits, and
# checks the merged table.md and table.tex byte for byte against the same sweep run locally
# without Slurm. Two trainings of the experiment have the same training-cache key and fall into
# different array tasks, which run at the same time on the shared cache folder: exactly one
# verified cache entry must be left. Everything it started is stopped on exit (trap).
#
# Usage: scripts/slurm/test-local.sh   (REPLAN_BIN names the binary, else it is built in the profile
# REPLAN_CARGO_PROFILE names, default release, under CARGO_TARGET_DIR;
# KEEP=1 keeps the temporary folder for a look at the logs)
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$(pwd)
t0=$(date +%s)
fail() {
  echo "test-local.sh: FAIL: $*" >&2
  exit 1
}
say() { echo "test-local.sh: $* ($(($(date +%s) - t0)) s)"; }

[ "$(id -u)" = 0 ] || fail "run as root: it installs Slurm and starts munged, slurmctld and slurmd"
profile=${REPLAN_CARGO_PROFILE:-release}
replan=${REPLAN_BIN:-${CARGO_TARGET_DIR:-$repo/target}/$([ "$profile" = dev ] && echo debug || echo "$profile")/replan}
if [ -z "${REPLAN_BIN:-}" ]; then   # a no-op when the binary is up to date
  say "building the $profile binary"
  cargo build -q --profile "$profile" --locked -p replan || fail "cargo build --profile $profile -p replan failed"
fi
[ -x "$replan" ] || fail "no binary at $replan (cargo build --profile $profile -p replan, or set REPLAN_BIN)"
replan=$(realpath "$replan")

# --- Slurm and munge from Debian's packages -------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
  || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
  say "installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  # another apt-get (a helper, unattended upgrades) may hold the lock for a while: wait for it
  apt-get -o DPkg::Lock::Timeout=600 -qq update >/dev/null || fail "apt-get update failed"
  apt-get -o DPkg::Lock::Timeout=600 -qq install -y --no-install-recommends slurm-wlm munge \
    >/dev/null || fail "apt-get install slurm-wlm munge failed"
fi

# --- a temporary cluster ----------------------------------------------------------------------
work=$(mktemp -d /tmp/replan-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
  local rc=$?
  if [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ]; then
    scancel --quiet --user=root >/dev/null 2>&1 || true
  fi
  # only the daemons this script started, by their ids
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  if [ "${KEEP:-0}" = 1 ] || [ "$rc" != 0 ]; then
    echo "test-local.sh: logs kept in $work" >&2
  else
    rm -rf "$work"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

mkdir -p "$work"/{munge,state,spool,log,run,cache,out}
# munged wants its key private and its folders not writable by others
chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/log/munged.log" \
  --seed-file="$work/munge/munge.seed" --foreground 2>>"$work/log/munged.log" &
pids+=($!)
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || fail "munged did not start (see $work/log/munged.log)"

node=$(hostname -s)
# this machine's CPUs and memory as slurmd itself sees them
hw=$(slurmd -C | head -1)
cpus=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<<"$hw")
mem=$(sed -n 's/.* RealMemory=\([0-9]*\).*/\1/p' <<<"$hw")
[ -n "$cpus" ] && [ -n "$mem" ] || fail "slurmd -C gave no CPUs/RealMemory: $hw"
port0=${SLURM_TEST_PORT:-16817}
export SLURM_CONF="$work/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=replan-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port0
SlurmdPort=$((port0 + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >>"$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -N "$node" -f "$SLURM_CONF" >>"$work/log/slurmd.out" 2>&1 &
pids+=($!)
say "$(sbatch --version); slurm.conf: node $node, $cpus CPUs, $mem MB; waiting for it to be idle"
state=""
for _ in $(seq 120); do
  state=$(sinfo -h -N -n "$node" -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || fail "node $node is not idle after 60 s (state '$state'; see $work/log)"

# --- the experiment: two trainings with one cache key, in different tasks ---------------------
# Jobs in order: train-dqn-s0, train-twin-s0, then their evaluations; task K of 2 owns the jobs
# with index % 2 == K - 1 and the evaluation of its own training, so each task starts with its
# training and the two identical trainings (a few seconds each) run at the same time into the
# shared cache.
exp="$work/slurm-test.toml"
train='timesteps = 3000, envs = 2, buffer = 400, dqn = { learning_starts = 60, batch_size = 16, net_arch = [16, 16] }'
cat >"$exp" <<EOF
name = "slurm-test"
maps = [16]
strategies = [{ train = { $train } }, { label = "twin", train = { $train } }]
episodes = 3
EOF

# --- the array and its merge job ---------------------------------------------------------------
out="$work/out/slurm"
export REPLAN_BIN="$replan" REPLAN_CACHE="$work/cache"
sb=(--parsable --cpus-per-task=1 --mem=1G --time=00:10:00 --chdir="$repo")
jid=$(sbatch "${sb[@]}" --array=1-2 --output="$work/log/run-%A_%a.out" \
  scripts/slurm/sweep-array.sbatch run "$exp" "$out") || fail "sbatch of the array was refused"
# --array=1: the sbatch file's own #SBATCH --array would make the merge an array too
mid=$(sbatch "${sb[@]}" --array=1 --dependency=afterok:"$jid" --kill-on-invalid-dep=yes \
  --output="$work/log/merge-%A.out" scripts/slurm/sweep-array.sbatch merge "$exp" "$out") \
  || fail "sbatch of the merge job was refused"
say "submitted array $jid (2 tasks) and merge job $mid"
left=1
for _ in $(seq 600); do
  left=$(squeue -h -j "$jid,$mid" 2>/dev/null | wc -l)
  [ "$left" = 0 ] && break
  sleep 0.5
done
[ "$left" = 0 ] || fail "jobs still queued or running after 300 s (see $work/log)"
job_states=$(scontrol -o show job "$jid" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | sort -u | tr '\n' ' ')
merge_state=$(scontrol -o show job "$mid" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
[ "$job_states" = "COMPLETED " ] || fail "array tasks ended as: $job_states(see $work/log/run-*.out)"
[ "$merge_state" = COMPLETED ] || fail "merge job ended as $merge_state (see $work/log/merge-*.out)"
grep -q "train-16-dijkstra-dwa-dqn-s0: 3000 transitions in" "$work"/log/run-*_1.out \
  && grep -q "train-16-dijkstra-dwa-twin-s0: 3000 transitions in" "$work"/log/run-*_2.out \
  || fail "the two same-key trainings did not both train, in different tasks (see $work/log/run-*.out)"
say "array and merge job completed; both tasks trained the same cache key at once"

# --- one verified cache entry, nothing half-written ------------------------------------------
entries=$(find "$work/cache/train" -mindepth 1 -maxdepth 1 | wc -l)
[ "$entries" = 1 ] || fail "expected one cache entry in $work/cache/train, found $entries: $(ls -A "$work/cache/train")"
entry=$(find "$work/cache/train" -mindepth 1 -maxdepth 1)
[ -f "$entry/manifest.json" ] || fail "cache entry $entry has no manifest.json"
# every file of the manifest has the recorded SHA-256
python3 - "$entry" <<'PY' || fail "cache entry $entry does not match its manifest"
import hashlib, json, os, sys
d = sys.argv[1]
m = json.load(open(os.path.join(d, "manifest.json")))
for name, want in m["sha256"].items():
    got = hashlib.sha256(open(os.path.join(d, name), "rb").read()).hexdigest()
    sys.exit(f"{name}: {got} != {want}") if got != want else None
PY

# --- the same sweep locally, without Slurm or cache -------------------------------------------
local="$work/out/local"
REPLAN_CACHE=off "$replan" --quiet --threads 1 sweep --experiment "$exp" --out "$local" >"$work/log/local.out" \
  || fail "the local sweep failed (see $work/log/local.out)"
"$replan" table "$local" >"$local/table.merged.md"
"$replan" table "$local" --format tex >"$local/table.merged.tex"
cmp "$out/table.md" "$local/table.merged.md" \
  || fail "merged table.md differs from the local sweep's: diff $out/table.md $local/table.merged.md"
cmp "$out/table.tex" "$local/table.merged.tex" \
  || fail "merged table.tex differs from the local sweep's"
for j in train-16-dijkstra-dwa-dqn-s0 train-16-dijkstra-dwa-twin-s0; do
  cmp "$out/jobs/$j/model.safetensors" "$local/jobs/$j/model.safetensors" \
    || fail "$j: the model from Slurm differs from the local one"
done
say "PASS: the Slurm array's merged table equals the local sweep's byte for byte"
