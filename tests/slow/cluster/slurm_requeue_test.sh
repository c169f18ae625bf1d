#!/usr/bin/env bash
# cluster/uniplanner.sbatch under a real Slurm (the machine's own, or a one-node Slurm on 127.0.0.1
# started here): the tiny pipeline is submitted with 2 tasks; SIGUSR1 to the batch shell mid-phase
# (what --signal=B:USR1@... or `scancel --signal=USR1 --batch` send) must make every rank checkpoint
# and exit 0 and the job requeue itself; in the requeued run SIGTERM to the batch shell (a
# preemption) must do the same; the third run resumes and finishes with the params_sha256 of an
# uninterrupted run. Exit 77 (ctest: skipped) only when no Slurm can run on this machine.
set -euo pipefail
source "$UNIPLANNER_SOURCE_DIR/tests/common/tiny_run.sh"
source "$UNIPLANNER_SOURCE_DIR/tests/common/one_node_slurm.sh"
work=$(mktemp -d /tmp/uniplanner_slurm.XXXXXX)
job=
cleanup() {
  [ -z "$job" ] || scancel "$job" 2>/dev/null || true
  slurm_stop
  rm -rf "$work"
}
trap cleanup EXIT
# Open MPI's launcher and transports on loopback only.
export OMPI_MCA_oob_tcp_if_include=lo OMPI_MCA_btl_tcp_if_include=lo
# Enough epochs that the job is still training when each signal comes (the tiny network trains an
# epoch in about 20-30 ms; with 6 epochs per phase the whole job ended before the first signal).
TINY_OVERRIDES+=(gftm.epochs=300 main.epochs=300 hftdn.epochs=6)

tiny_train "$work/reference" "$work/data" > "$work/reference.log" 2>&1 || { cat "$work/reference.log"; fail "reference run failed"; }
expected=$(params_of "$work/reference/final.ckpt")
echo "uninterrupted 2-rank run: params_sha256=$expected"

slurm_start "$work/slurm" || exit $?

job_field() { scontrol show job "$job" | tr ' ' '\n' | sed -n "s/^$1=//p"; }
# newest_step_checkpoint: the newest periodic (mid-phase) checkpoint of the job's run, or nothing.
newest_step_checkpoint() { ls -t "$work/run/checkpoints"/*-step-*.ckpt 2>/dev/null | head -n 1 || true; }
# await SECONDS WHAT COMMAND...: COMMAND must succeed within SECONDS, or the test fails.
await() {
  local seconds=$1 what=$2
  shift 2
  wait_until "$seconds" "$@" || { tail -n 30 "$work"/job.out 2>/dev/null; fail "$what not within $seconds s"; }
}
running() { [ "$(job_field JobState)" = RUNNING ]; }
checkpoint_newer_than() { local newest; newest=$(newest_step_checkpoint); [ -n "$newest" ] && [ "$newest" -nt "$1" ]; }
requeued_and_held() { [ "$(job_field Restarts)" = "$1" ] && [ "$(job_field JobState)" = PENDING ]; }

job=$(sbatch --parsable --ntasks=2 --ntasks-per-node=2 --time=10:00 --open-mode=append --output="$work/job.out" \
  "$UNIPLANNER_SOURCE_DIR/cluster/uniplanner.sbatch" "$UNIPLANNER_SOURCE_DIR/launch/configs/quickstart.yaml" \
  "${TINY_OVERRIDES[@]}" run_dir="$work/run" data.dir="$work/data")
echo "submitted job $job"
touch "$work/submitted"

# stop_and_requeue SIGNAL RESTARTS: once the run has written a mid-phase checkpoint, SIGNAL to the
# batch shell; then the ranks must checkpoint and exit 0, and the job must be pending again with
# RESTARTS restarts.
stop_and_requeue() {
  local signal=$1 restarts=$2
  await 120 "the run's next mid-phase checkpoint" checkpoint_newer_than "$work/submitted"
  running || fail "job $job is $(job_field JobState) when a checkpoint appeared"
  scancel --signal="$signal" --batch "$job"
  echo "SIG$signal to the batch shell of job $job (newest checkpoint $(basename "$(newest_step_checkpoint)"))"
  await 120 "requeue after SIG$signal" requeued_and_held "$restarts"
  grep -q "uniplanner.sbatch: SIG$signal received, asking every rank to checkpoint" "$work/job.out" \
    || fail "the batch script did not log SIG$signal"
  local stop_line
  stop_line=$(grep "stop requested: checkpointed" "$work/job.out" | tail -n 1)
  [ "$(grep -c "stop requested: checkpointed" "$work/job.out")" = "$restarts" ] || fail "no checkpoint after SIG$signal"
  grep -q "uniplanner.sbatch: checkpointed before finishing; requeueing job $job" "$work/job.out" \
    || fail "mpirun did not exit 0 after SIG$signal (no requeue by the script)"
  echo "ranks: ${stop_line#*] }"
  echo "job $job requeued: Restarts=$(job_field Restarts), $(job_field JobState) ($(job_field Reason))"
  # Slurm holds a requeued job for about two minutes (its fixed requeue delay, Reason=BeginTime);
  # release it now so the test stays short.
  scontrol update JobId="$job" StartTime=now
  touch "$work/submitted"
  await 60 "the requeued job's start" running
}

stop_and_requeue USR1 1
stop_and_requeue TERM 2

await 300 "the job's completion" bash -c "scontrol show job $job | grep -q 'JobState=COMPLETED'"
[ "$(job_field ExitCode)" = 0:0 ] || fail "job ended with ExitCode $(job_field ExitCode)"
resumes=$(grep -c "resuming from" "$work/job.out" || true)
grep "resuming from" "$work/job.out" | sed 's/^.*\] \[/resumed: [/'
[ "$resumes" -ge 2 ] || fail "the requeued runs did not resume from the checkpoints ($resumes resumes logged)"
[ -f "$work/run/final.ckpt" ] || fail "no final.ckpt after the job completed"
got=$(params_of "$work/run/final.ckpt")
[ "$got" = "$expected" ] || fail "after two requeues params_sha256=$got, expected $expected"
echo "job $job completed after $(job_field Restarts) requeues: params_sha256=$got, equal to the uninterrupted run"
