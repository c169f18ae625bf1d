#!/usr/bin/env bash
# An error on one rank ends the whole 2-rank job, non-zero, with its message (rank, file, cause),
# within 30 s: never a job left waiting in a collective (issue 21 item 1). Four errors:
#   read_only_run_dir  rank 0 cannot write run_dir (a read-only mount) while rank 1 waits;
#   no_data            data.generate_when_absent=false and data.dir holds no data;
#   bad_npz            a random *.npz among the training scenes (rank 0 packs data.dir);
#   bad_eval_scene     eval on 2 ranks, the bad scene in rank 1's share of the held-out scenes;
#   full_disk          the run_dir's file system (a 900 KiB tmpfs) fills while rank 0 writes the final
#                      checkpoint: the step checkpoints before it stay intact, and once space is freed
#                      the rerun resumes and ends with the parameters of an uninterrupted run;
#   step_error         rank 1 throws inside a training step (UNIPLANNER_TEST_FAULT=error:...), an
#                      error no step agrees on: rank 0 waits in the gradient all-reduce until rank 1,
#                      alone in main()'s handler, ends the job.
set -uo pipefail
source "$UNIPLANNER_SOURCE_DIR/tests/common/tiny_run.sh"
config=$UNIPLANNER_SOURCE_DIR/launch/configs/quickstart.yaml
main_only=(ablation.gftm=false ablation.s2d=false ablation.hftdn=false)  # the main network alone: quick
work=$(mktemp -d /tmp/uniplanner_rank_failure.XXXXXX)
read_only="" tmpfs=""
cleanup() {
  [[ -z "$read_only" ]] ||
    umount "$read_only" 2> /dev/null || chattr -i "$read_only" 2> /dev/null || chmod u+w "$read_only"
  [[ -z "$tmpfs" ]] || umount "$tmpfs"
  rm -rf "$work"
}
trap cleanup EXIT

# run_job NAME COMMAND...: runs it (killed after 120 s); sets $status, $elapsed_ms and $log.
run_job() {
  local name=$1; shift
  log="$work/$name.log"
  local start; start=$(date +%s%N)
  timeout 120 "$@" > "$log" 2>&1
  status=$?
  elapsed_ms=$(( ($(date +%s%N) - start) / 1000000 ))
  echo "--- $name: exit status $status after $elapsed_ms ms"
}
# expect_failed NAME PATTERN...: the job ended non-zero within 30 s and its output has each pattern.
expect_failed() {
  local name=$1; shift
  [[ $status -ne 124 ]] || { cat "$log"; fail "$name: the job hung until timeout(1) killed it"; }
  [[ $status -ne 0 ]] || { cat "$log"; fail "$name: the job exited successfully"; }
  (( elapsed_ms < 30000 )) || { cat "$log"; fail "$name: the job ended only after $elapsed_ms ms"; }
  for pattern in "$@"; do
    grep -qE -- "$pattern" "$log" || { cat "$log"; fail "$name: no line matching '$pattern'"; }
  done
}
train() {  # train RUN_DIR DATA_DIR [overrides]: the tiny pipeline, main network only
  local run_dir=$1 data_dir=$2; shift 2
  "$UNIPLANNER_BIN" train --config "$config" "${TINY_OVERRIDES[@]}" \
    run_dir="$run_dir" data.dir="$data_dir" "${main_only[@]}" main.epochs=1 "$@"
}

# A read-only directory: a read-only bind mount as root (root writes through file modes), else modes.
make_read_only() {
  if [[ $EUID -ne 0 ]]; then chmod a-w "$1"
  elif ! { mount --bind "$1" "$1" && mount -o remount,bind,ro "$1"; } 2> /dev/null; then chattr +i "$1"
  fi
  read_only=$1
  if touch "$1/probe" 2> /dev/null; then fail "could not make $1 read-only"; fi
}

mkdir "$work/run_ro"
make_read_only "$work/run_ro"
run_job read_only_run_dir "${MPIRUN[@]}" "$UNIPLANNER_BIN" train --config "$config" \
  "${TINY_OVERRIDES[@]}" run_dir="$work/run_ro/run" data.dir="$work/data_ro"
denied="(Read-only|Operation not permitted|Permission denied)"
expect_failed read_only_run_dir \
  "uniplanner: error: rank 0 of 2: (.*$work/run_ro/run.*$denied|.*$denied.*$work/run_ro/run)" \
  "uniplanner: error: rank 1 of 2: .*failed on rank 0"

mkdir "$work/empty"
run_job no_data "${MPIRUN[@]}" "$UNIPLANNER_BIN" train --config "$config" \
  "${TINY_OVERRIDES[@]}" run_dir="$work/run_no_data" data.dir="$work/empty" data.generate_when_absent=false
expect_failed no_data "uniplanner: error: rank 0 of 2: $work/empty: no scenes/train and pairs/train .npz files"

# One good run (one process) makes the data and a checkpoint for the cases below.
train "$work/run" "$work/data" > "$work/good.log" 2>&1 || { cat "$work/good.log"; fail "the tiny training run failed"; }

cp -r "$work/data" "$work/data_bad"
rm "$work/data_bad/SYNTHETIC"  # prepared data, used as it is (synthetic data would be regenerated here)
head -c 3000 /dev/urandom > "$work/data_bad/scenes/train/scene_999999.npz"
run_job bad_npz "${MPIRUN[@]}" "$UNIPLANNER_BIN" train --config "$config" \
  "${TINY_OVERRIDES[@]}" run_dir="$work/run_bad_npz" data.dir="$work/data_bad" "${main_only[@]}"
expect_failed bad_npz "uniplanner: error: rank 0 of 2: .*scene_999999\.npz"

# Four held-out scenes, the last one garbage: rank 1's share, whether scenes are dealt in blocks or round-robin.
mkdir "$work/eval_scenes"
scenes=("$work"/data/scenes/heldout/*.npz)
for i in 0 1 2; do cp "${scenes[$i]}" "$work/eval_scenes/"; done
head -c 3000 /dev/urandom > "$work/eval_scenes/zz_bad_scene.npz"
run_job bad_eval_scene "${MPIRUN[@]}" "$UNIPLANNER_BIN" eval --checkpoint "$work/run/final.ckpt" \
  --data "$work/eval_scenes" --csv "$work/eval.csv"
expect_failed bad_eval_scene "uniplanner: error: rank 1 of 2: .*zz_bad_scene\.npz"
# Two step checkpoints (365 KB each at this size) fit in 900 KiB, the final checkpoint does not.
if [[ $EUID -eq 0 ]] && mkdir "$work/small" && mount -t tmpfs -o size=900k tmpfs "$work/small"; then
  tmpfs=$work/small
  two_ranks_train=("${MPIRUN[@]}" "$UNIPLANNER_BIN" train --config "$config" "${TINY_OVERRIDES[@]}"
                   data.dir="$work/data" "${main_only[@]}" main.epochs=1)
  run_job full_disk "${two_ranks_train[@]}" run_dir="$tmpfs/run"
  expect_failed full_disk "uniplanner: error: rank 0 of 2: .*$tmpfs/run/checkpoints/main-final.ckpt.*No space left" \
    "uniplanner: error: rank 1 of 2: writing the final checkpoint failed on rank 0"
  for step in 1 2; do
    params_of "$tmpfs/run/checkpoints/main-step-00000000$step.ckpt" > /dev/null ||
      fail "full_disk: step checkpoint $step is not intact"
  done
  mount -o remount,size=8m "$tmpfs"
  "${two_ranks_train[@]}" run_dir="$tmpfs/run" > "$work/resumed.log" 2>&1 || { cat "$work/resumed.log"; fail "no resume"; }
  grep -q "resuming from .*main-step-000000002.ckpt" "$work/resumed.log" ||
    { cat "$work/resumed.log"; fail "full_disk: the rerun did not resume from step 2"; }
  "${two_ranks_train[@]}" run_dir="$work/run_whole" > "$work/whole.log" 2>&1 || { cat "$work/whole.log"; fail "no run"; }
  [[ "$(params_of "$tmpfs/run/final.ckpt")" == "$(params_of "$work/run_whole/final.ckpt")" ]] ||
    fail "full_disk: the resumed run's parameters differ from an uninterrupted run's"
else
  echo "SKIP full_disk: mounting a small tmpfs needs root"
fi

run_job step_error env UNIPLANNER_TEST_FAULT=error:main:1:2 "${MPIRUN[@]}" -x UNIPLANNER_TEST_FAULT \
  "$UNIPLANNER_BIN" train --config "$config" "${TINY_OVERRIDES[@]}" run_dir="$work/run_step_error" \
  data.dir="$work/data" "${main_only[@]}"
expect_failed step_error \
  "uniplanner: error: rank 1 of 2: UNIPLANNER_TEST_FAULT: an error on rank 1 in phase main step 2"
# Rank 0 never failed: it waited in the all-reduce until rank 1's MPI_Abort ended it.
! grep -q "uniplanner: error: rank 0" "$log" || { cat "$log"; fail "step_error: rank 0 reported an error of its own"; }
echo "PASS: each error on one rank ended the 2-rank job within 30 s with its message"
