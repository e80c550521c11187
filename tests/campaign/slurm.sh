#!/usr/bin/env bash
# The Slurm path of a campaign, for real: installs Slurm and munge from Debian (when missing), starts a
# one-node cluster on loopback in the foreground (munged, slurmctld -D, slurmd -D; no systemd needed),
# expands tests/campaign/slurm.yaml (three cell-small points), submits it with `scripts/campaign slurm` as a
# job array, gives its longest point a time limit shorter than its run, waits, and checks that every point
# finished, the long one through checkpoints and requeues (several segments in its run.json, its series
# continuous), then stops the daemons. Needs root (or sudo) for the packages and the daemons.
#
#   tests/campaign/slurm.sh     # about 5 minutes (Slurm holds a requeued task 2 minutes); exit 0 when all passed
#
# TRIBOSIM names the binary (default: build/native/tribosim, built by scripts/run).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
sudo=""
[ "$(id -u)" = 0 ] || sudo="sudo"
fail() { echo "slurm.sh: FAILED: $*" >&2; exit 1; }

# 1. packages
missing=()
for p in slurmctld slurmd slurm-client munge parallel; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm.sh: installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
export TRIBOSIM=${TRIBOSIM:-$root/build/native/tribosim}
if [ ! -x "$TRIBOSIM" ]; then
  scripts/setup
  cmake --preset native >/dev/null && cmake --build --preset native -j "$(nproc)" --target tribosim >/dev/null
fi

# 2. a one-node cluster in a scratch folder (../shared/PLATFORM.md)
scratch=$(mktemp -d /tmp/tribosim-slurm.XXXXXX)
host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$scratch"/{state,spool,log}
cat >"$scratch/slurm.conf" <<EOF
ClusterName=tribosim-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/log/slurmctld.log
SlurmdLogFile=$scratch/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$scratch/slurm.conf
pids=()
stop() {
  scontrol shutdown >/dev/null 2>&1 || true
  sleep 1
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  [ -n "${munged_pid:-}" ] && $sudo kill "$munged_pid" 2>/dev/null || true
}
trap stop EXIT
$sudo mkdir -p /run/munge /var/log/munge /var/lib/munge
$sudo chown munge:munge /run/munge /var/log/munge /var/lib/munge
[ -f /etc/munge/munge.key ] || $sudo /usr/sbin/mungekey --create
if ! pgrep -x munged >/dev/null; then
  $sudo runuser -u munge -- /usr/sbin/munged --foreground &
  munged_pid=$!
  sleep 1
fi
$sudo slurmctld -D -f "$SLURM_CONF" >"$scratch/log/slurmctld.out" 2>&1 &
pids+=($!)
$sudo slurmd -D -f "$SLURM_CONF" >"$scratch/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %T | grep -q idle || fail "the node did not come up (logs in $scratch/log)"
echo "slurm.sh: one-node cluster up ($host, $cpus CPUs; $scratch)"

# 3. the sweep, as a job array; the long point gets a time limit of 1 minute
# (a folder name with a space and shell text in it: the job script must not run it, nor split at the space)
out="$scratch/camp a\$(touch HERE)"
"$TRIBOSIM" sweep tests/campaign/slurm.yaml -o "$out"
long="$out/$(sed -n 3p "$out/points.list")"
# USR1 40 s before the limit (Slurm sends it up to a minute early: a segment of the long point may be short)
scripts/campaign slurm "$out" --time 00:10:00 --throttle 2 --signal-before 40 --no-submit
job=$(sbatch --parsable --chdir="$out" --export "ALL,TRIBOSIM=$TRIBOSIM" "$out/slurm.sbatch")
echo "slurm.sh: submitted array job $job"
scontrol update JobId="${job}_3" TimeLimit=00:01:00 || fail "could not shorten the limit of task 3"
squeue -h -j "$job" -o "%i %l %T" || true
# 4. wait for the array (requeued tasks are the same job: wait until none is left in the queue)
deadline=$((SECONDS + 900))
while squeue -h -j "$job" 2>/dev/null | grep -q .; do
  [ $SECONDS -lt $deadline ] || fail "the array did not end within 15 minutes"
  sleep 5
done

# 5. every point finished; the long one in several segments, through its checkpoints
while read -r p; do
  p="$out/$p"
  grep -q '"status": "completed"' "$p/run.json" || fail "$p did not finish: $(cat "$p/tribosim.log")"
  echo "slurm.sh: finished $p"
done <"$out/points.list"
segments=$(/usr/bin/python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['segments']))" "$long/run.json")
[ "$segments" -ge 2 ] || fail "$long ran in $segments segment(s): its time limit did not stop it"
for f in "$out/HERE" "$scratch/HERE" HERE; do [ ! -e "$f" ] || fail "the folder's name ran as shell text ($f)"; done
requeues=$(grep -c "requeued" "$out"/slurm-*_3.out || true)
[ "$requeues" -ge 1 ] || fail "task 3 was never requeued"
# the series of the long point is one continuous run: strictly increasing times, one row per interval
/usr/bin/python3 - "$long/series.csv" <<'EOF' || fail "the long point's series is not continuous"
import sys
t = [float(l.split(",")[0]) for l in open(sys.argv[1]).read().splitlines()[1:]]
steps = [round(x / 1e-7) for x in t]
assert steps == list(range(len(steps))), "rows are not t = 0, 0.1 us, ... without gaps or repeats"
EOF
echo "slurm.sh: the long point finished through its checkpoint in $segments segments ($requeues requeues)"
echo "slurm.sh: passed"
