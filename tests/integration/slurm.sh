#!/usr/bin/env bash
# The smoke job (shortened to 60 frames a sequence) through `debias submit` on a real single-node
# Slurm (slurmctld, slurmd and munged started here, without systemd, in a temporary folder):
#   1. every unit submitted, run to the end: report.json and every trajectory identical to a
#      local `debias run` of the same job;
#   2. one sequence task cancelled (scancel) mid-extract: its dependents are cancelled, a second
#      `debias submit` resubmits only the incomplete units; the resubmitted task is requeued
#      (scontrol requeue, as on preemption) mid-extract and resumes; the end is identical again.
# `debias status` is shown before and after. Skipped (exit 77) without the Slurm binaries.
# Usage: slurm.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
for b in slurmctld slurmd sbatch squeue scancel sinfo munged; do
  command -v "$b" > /dev/null || { echo "SKIP: $b not installed (scripts/install-deps.sh installs Slurm and munge)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "SKIP: the test cluster runs as root (SlurmUser=root)"; exit 77; }

tmp=$(mktemp -d /tmp/debias-slurm.XXXXXX)
chmod 755 "$tmp"
export SLURM_CONF="$tmp/slurm.conf"
stop_pid() {  # stops the daemon whose pid file is $1, SIGKILL after 5 s
  local f=$1 pid
  [ -f "$f" ] || return 0
  pid=$(cat "$f")
  kill "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -9 "$pid" 2>/dev/null || true
}
cleanup() {
  if [ -f "$tmp/slurmctld.pid" ]; then
    scancel --quiet --user=root 2>/dev/null || true
    for _ in $(seq 100); do [ -z "$(squeue -h -t running,completing -o %i 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  stop_pid "$tmp/slurmd.pid"
  stop_pid "$tmp/slurmctld.pid"
  stop_pid "$tmp/munge/munged.pid"
  rm -rf "$tmp"
}
trap cleanup EXIT

# --- a private munge and a single-node Slurm on localhost
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
munged --force --socket="$tmp/munge/socket" --key-file="$tmp/munge/munge.key" --log-file="$tmp/log/munged.log" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/seed"
port=$(( 20000 + RANDOM % 20000 ))  # two test clusters on one machine must not share a port
cat > "$SLURM_CONF" <<CONF
ClusterName=debiastest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$(( port + 1 ))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
KillWait=10
MinJobAge=3600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 RealMemory=3000 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -i -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF" -N localhost
up=0
for _ in $(seq 100); do
  if sinfo -h -o %T 2>/dev/null | grep -q idle; then up=1; break; fi
  sleep 0.2
done
[ "$up" = 1 ] || { echo "slurm did not come up"; tail -20 "$tmp/log/"*.log; exit 1; }
echo "slurm up: $(sinfo -h -o '%P %D %T %c')"

# --- the job: the smoke job, 60 frames a sequence, extraction in batches of 4 frames
job="$src/jobs/smoke.yaml"
sets=(--set "stages.extract.batch_frames=4")
for i in 0 1 2 3 4; do sets+=(--set "dataset.sim.sequences[$i].max_frames=60"); done

start=$(date +%s)
"$debias" run "$job" --set output="$tmp/local" "${sets[@]}" 2> "$tmp/local.log" || { tail -30 "$tmp/local.log"; exit 1; }
echo "local run: $(( $(date +%s) - start )) s"

wait_idle() {  # until no job of the cluster is pending or running (at most 10 min)
  for _ in $(seq 3000); do
    [ -z "$(squeue -h -t pending,running,configuring,completing,suspended -o %i)" ] && return 0
    sleep 0.2
  done
  echo "jobs still queued after 10 min:"; squeue; return 1
}
identical() {  # report.json and every trajectory of output $1 identical to the local run's
  local out=$1 f
  cmp "$tmp/local/report.json" "$out/report.json" || { echo "$out/report.json differs from the local run"; exit 1; }
  (cd "$tmp/local/poses" && find . -name '*.txt' | sort) > "$tmp/local.list"
  (cd "$out/poses" && find . -name '*.txt' | sort) > "$tmp/other.list"
  cmp "$tmp/local.list" "$tmp/other.list" || { echo "trajectories differ:"; diff "$tmp/local.list" "$tmp/other.list"; exit 1; }
  while read -r f; do cmp "$tmp/local/poses/$f" "$out/poses/$f"; done < "$tmp/local.list"
  echo "$out: report.json and $(wc -l < "$tmp/local.list") trajectories identical to the local run"
}
show_logs() { tail -n 15 "$1"/slurm/logs/*.log || true; }

# --- case 1: the whole job through the scheduler
start=$(date +%s)
"$debias" submit "$job" --set output="$tmp/one" "${sets[@]}" | tee "$tmp/submit1.txt"
grep -q "5 of 5 sequence units, 4 of 4 fold units, 1 of 1 finish unit" "$tmp/submit1.txt"
wait_idle || { show_logs "$tmp/one"; exit 1; }
finish=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[-1]["units"]["finish"])' "$tmp/one/slurm/submitted.json")
state=$(squeue -h -t all -o %T -j "$finish")
[ "$state" = COMPLETED ] || { echo "finish job $finish: $state"; show_logs "$tmp/one"; exit 1; }
echo "case 1: through slurm in $(( $(date +%s) - start )) s"
identical "$tmp/one"
"$debias" status "$job" --set output="$tmp/one" "${sets[@]}" --engine slurm
grep -q "cv: .* folds from" "$tmp/one/slurm/logs/"finish-*.log || { echo "the finish unit did not merge the folds"; exit 1; }
# The calibrate stage in units too: each sequence unit its drive's equations, each fold unit its
# fold's odometry runs; the finish unit only the drive without ground truth's run.
for s in s00 s01 s02 s03; do
  grep -q "calibrate $s: .*(the correct stage decides)" "$tmp/one/slurm/logs/"folds-*.log ||
    { echo "no fold unit computed calibrate's fold $s"; show_logs "$tmp/one"; exit 1; }
done
if grep -q "(the correct stage decides)" "$tmp/one/slurm/logs/"{finish,sequences}-*.log; then
  echo "a sequence or the finish unit computed a calibrate fold"; exit 1
fi
grep -q "calibrate s02: its equations only" "$tmp/one/slurm/logs/"sequences-*.log ||
  { echo "s02's sequence unit did not write its equations"; exit 1; }
grep -q "calibrate t00: odometry with the calibration of 4 training drives" "$tmp/one/slurm/logs/"finish-*.log ||
  { echo "the finish unit did not run t00 with the calibration"; exit 1; }
"$debias" submit "$job" --set output="$tmp/one" "${sets[@]}" | grep -q "nothing submitted" || {
  echo "a complete job was submitted again"; exit 1; }

# --- case 2: one sequence task cancelled mid-extract, then resubmitted
out="$tmp/two"
"$debias" submit "$job" --set output="$out" "${sets[@]}" > "$tmp/submit2.txt"
task=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[-1]["units"]["sequence s01"])' "$out/slurm/submitted.json")
# While its units are queued, a second submit is refused instead of submitting them twice.
set +e
"$debias" submit "$job" --set output="$out" "${sets[@]}" > "$tmp/twice.txt" 2>&1
rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "still queued or running" "$tmp/twice.txt" || { echo "a submit while queued: exit $rc"; cat "$tmp/twice.txt"; exit 1; }
cancelled=0
for _ in $(seq 3000); do
  if [ "$(squeue -h -t all -o %T -j "$task")" = RUNNING ] && ls "$out/store/s01/extract.partial/"batch_*.h5 > /dev/null 2>&1; then
    scancel "$task"
    cancelled=1
    break
  fi
  sleep 0.1
done
[ "$cancelled" = 1 ] || { echo "sequence task $task never ran an extraction to cancel"; exit 1; }
echo "case 2: cancelled $task mid-extract"
wait_idle || { show_logs "$out"; exit 1; }
"$debias" status "$job" --set output="$out" "${sets[@]}" --engine slurm | tee "$tmp/status-before.txt"
grep -qE "^s01 +partial" "$tmp/status-before.txt" || { echo "s01's extraction is not partial"; exit 1; }
grep -qE "^s00 +complete +complete +complete" "$tmp/status-before.txt" || { echo "s00 did not complete"; exit 1; }
grep -q "finish not complete .*CANCELLED" "$tmp/status-before.txt" || { echo "the finish job was not cancelled"; exit 1; }
grep -q "stopped by SIGTERM" "$out/slurm/logs/sequences-"*_1.log || { echo "no clean stop in the cancelled task's log"; show_logs "$out"; exit 1; }
"$debias" submit "$job" --set output="$out" "${sets[@]}" | tee "$tmp/resubmit.txt"
grep -q "1 of 5 sequence units, 4 of 4 fold units, 1 of 1 finish unit" "$tmp/resubmit.txt" || {
  echo "the resubmission is not just the incomplete units"; exit 1; }
grep -q "^#SBATCH --array=1$" "$out/slurm/sequences.sbatch" || { echo "sequences.sbatch: not only s01"; exit 1; }
# The resubmitted task requeued by the scheduler (as on preemption) once it stored another batch:
# SIGTERM, back to the queue (released at once instead of after Slurm's requeue delay), resumed.
task=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[-1]["units"]["sequence s01"])' "$out/slurm/submitted.json")
stored=$(ls "$out/store/s01/extract.partial/" | grep -c "^batch_" || true)
for _ in $(seq 3000); do
  now=$(ls "$out/store/s01/extract.partial/" 2> /dev/null | grep -c "^batch_" || true)
  [ "$(squeue -h -t all -o %T -j "$task")" = RUNNING ] && [ "$now" -gt "$stored" ] && break
  sleep 0.1
done
scontrol requeue "$task"
for _ in $(seq 200); do  # until it is back in the queue, held by the requeue delay; then released
  case "$(squeue -h -t all -o '%T %r' -j "$task")" in
    "PENDING BeginTime") scontrol update JobId="$task" StartTime=now ;;
    "PENDING "* | RUNNING* | COMPLETED*) break ;;
  esac
  sleep 0.1
done
echo "case 2: requeued $task after $now of 15 batches"
wait_idle || { show_logs "$out"; exit 1; }
log=$(ls "$out/slurm/logs/sequences-${task%_*}_1.log")
grep -q "stopped by SIGTERM" "$log" || { echo "the requeued task did not stop cleanly"; cat "$log"; exit 1; }
echo "case 2: the requeued task ran $(grep -c 'stage extract (' "$log") times, extraction resumed $(grep -c '(resuming)' "$log") times"
"$debias" status "$job" --set output="$out" "${sets[@]}" --engine slurm | tee "$tmp/status-after.txt"
grep -q "units: 5 of 5 sequence, 4 of 4 fold, finish complete" "$tmp/status-after.txt"
grep -q "extract s01: .*(resuming)" "$log" || { echo "s01 did not resume its extraction"; exit 1; }
identical "$out"
echo "slurm: ok"
