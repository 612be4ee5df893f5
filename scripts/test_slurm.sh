#!/usr/bin/env bash
# The dataset on a real scheduler: starts a single-node Slurm (Debian's slurm-wlm and munge,
# run as plain daemons in a temporary folder, no systemd), submits the shipped array script
# examples/cluster/slurm_array.sh through `sbatch --wait` on a tiny override of
# examples/dataset.toml, merges the shards and checks the merged dataset. Every Slurm call is
# wrapped in a timeout (a dead slurmctld would make `sbatch --wait` wait forever); the
# daemons are stopped and the folder removed on exit. Run by scripts/test.sh.
#
#   scripts/test_slurm.sh [SHARDS]     (default 3; needs root for apt-get and the daemons)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SHARDS=${1:-3}
say() { echo "[test_slurm] $*" >&2; }

# --- packages ------------------------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurmctld slurmd slurm-client munge (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
fi
cargo build --release --quiet --manifest-path "$ROOT/Cargo.toml"
EPBR="$ROOT/target/release/epbr"

# --- a private munge and Slurm -----------------------------------------------------------
T=$(mktemp -d /tmp/epbr-slurm.XXXXXX)
PIDS=()
cleanup() {
    if [[ -n "${SLURM_CONF:-}" ]]; then timeout 10 scancel --quiet -u root 2>/dev/null || true; fi
    for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
    sleep 1
    for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null || true; done
    wait 2>/dev/null || true
    rm -rf "$T"
}
trap cleanup EXIT
mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/log" "$T/out"
chmod 755 "$T" "$T/munge"
mungekey -c -k "$T/munge.key" >/dev/null 2>&1 || dd if=/dev/urandom of="$T/munge.key" bs=1024 count=1 2>/dev/null
chmod 600 "$T/munge.key"
SOCK="$T/munge/munge.socket"
munged -F --force --key-file="$T/munge.key" --socket="$SOCK" --pid-file="$T/munge/munged.pid" \
    --seed-file="$T/munge/seed" --log-file="$T/log/munged.log" 2>>"$T/log/munged.out" &
PIDS+=($!)
for _ in $(seq 100); do munge -S "$SOCK" -n 2>/dev/null | unmunge -S "$SOCK" >/dev/null 2>&1 && break; sleep 0.1; done
munge -S "$SOCK" -n | unmunge -S "$SOCK" >/dev/null || { say "munged did not start"; cat "$T/log/munged.log" >&2; exit 1; }

HOST=$(hostname -s)
NODE=$(slurmd -C | head -1 | sed -E 's/ RealMemory=[0-9]+//; s/NodeName=[^ ]+/NodeName='"$HOST"'/')
export SLURM_CONF="$T/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=epbr
SlurmctldHost=$HOST(127.0.0.1)
AuthType=auth/munge
AuthInfo=socket=$SOCK
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MailProg=/bin/true
MinJobAge=5
$NODE NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=main Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
echo "CgroupPlugin=cgroup/v1" > "$T/cgroup.conf"
slurmctld -D -c -f "$SLURM_CONF" >>"$T/log/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >>"$T/log/slurmd.out" 2>&1 &
PIDS+=($!)
ready=
for _ in $(seq 150); do
    if [[ "$(timeout 5 sinfo -h -N -o %t 2>/dev/null | head -1)" == idle ]]; then ready=1; break; fi
    sleep 0.2
done
if [[ -z $ready ]]; then
    say "the Slurm node did not come up"; tail -20 "$T"/log/*.log >&2; exit 1
fi
say "Slurm is up ($(sinfo -h -N -o '%N %c CPUs %t'))"

# --- the shipped array script on a tiny override of the example job ------------------------
OUT="$T/out/dataset"
cd "$T"
if ! EPBR="$EPBR" timeout 900 sbatch --wait --quiet --array=0-$((SHARDS - 1)) \
    --cpus-per-task=1 --export=ALL "$ROOT/examples/cluster/slurm_array.sh" \
    "$ROOT/examples/dataset.toml" "$OUT" --spp 1 --width 24 --height 14; then
    say "sbatch --wait failed"; cat "$T"/epbr-dataset-*.log >&2 || true; exit 1
fi
"$EPBR" dataset merge "$OUT"

# --- checks --------------------------------------------------------------------------------
views=$(grep -c '"view"' "$OUT/manifest.jsonl")
manifests=$(ls "$OUT"/manifests/shard-*-of-"$SHARDS".jsonl | wc -l)
logs=$(ls "$T"/epbr-dataset-*.log | wc -l)
say "$views views in manifest.jsonl, $manifests shard manifests, $logs task logs"
[[ $views == 24 ]] || { say "expected 24 views"; exit 1; }
[[ $manifests == "$SHARDS" ]] || { say "expected $SHARDS shard manifests"; exit 1; }
[[ $logs == "$SHARDS" ]] || { say "expected $SHARDS array tasks"; exit 1; }
for k in $(seq 0 $((SHARDS - 1))); do
    n=$(wc -l < "$OUT/manifests/shard-$k-of-$SHARDS.jsonl")
    [[ $n -gt 0 ]] || { say "shard $k rendered nothing"; exit 1; }
done
grep -q '"spp_done": 1' "$OUT/views/000023/meta.json" || { say "the override did not apply"; exit 1; }
say "ok: $SHARDS Slurm array tasks rendered the 24 views; merged"
