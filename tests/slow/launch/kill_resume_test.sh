#!/usr/bin/env bash
# Kill-and-resume bit-exactness: an uninterrupted 2-rank run of the tiny pipeline gives the
# reference params_sha256; then a second run is killed with SIGKILL (every rank at once, as a
# node failure would) at random moments and restarted on the same run_dir each time, until it
# finishes. Its final params_sha256 must equal the reference. At least KILLS (default 5) kills
# must land mid-phase (the newest file a periodic checkpoint; others are not counted); each one's resume point (phase and step) is printed. A last round sends
# SIGUSR1 (what Slurm sends before preemption): every rank must checkpoint and exit 0.
set -euo pipefail
source "$UNIPLANNER_SOURCE_DIR/tests/common/tiny_run.sh"
kills_wanted=${KILLS:-5}
work=$(mktemp -d /tmp/uniplanner_kill_resume.XXXXXX)
trap 'rm -rf "$work"' EXIT
seed=${KILL_SEED:-$RANDOM}
RANDOM=$seed
echo "kill schedule seed $seed"

# More epochs than the other tiny runs: on an idle machine the tiny pipeline trains for well under
# a second after mpirun's start-up, so most random kills would land between phases.
TINY_OVERRIDES+=(gftm.epochs=6 main.epochs=6 hftdn.epochs=6)

start=$(date +%s.%N)
tiny_train "$work/reference" "$work/data" > "$work/reference.log" 2>&1 || { cat "$work/reference.log"; fail "reference run failed"; }
reference_seconds=$(echo "$(date +%s.%N) - $start" | bc)
expected=$(params_of "$work/reference/final.ckpt")
echo "reference run: ${reference_seconds} s, params_sha256=$expected"

# The newest checkpoint's phase and step, or "none".
resume_point() {
  local newest
  newest=$(ls -t "$1"/checkpoints/*.ckpt 2>/dev/null | head -n 1 || true)
  [ -n "$newest" ] && basename "$newest" .ckpt || echo none
}

kills=0
attempts=0
while true; do
  attempts=$((attempts + 1))
  [ $attempts -le 80 ] || fail "not enough mid-phase kills after 80 attempts"
  # A random delay within 80 % of the reference duration (milliseconds).
  max_ms=$(echo "$reference_seconds * 800 / 1" | bc)
  delay_ms=$(( (RANDOM * 32768 + RANDOM) % (max_ms > 500 ? max_ms : 500) + 200 ))
  deadline=$(( $(date +%s%3N) + delay_ms ))
  setsid bash -c "source '$UNIPLANNER_SOURCE_DIR/tests/common/tiny_run.sh'; tiny_train '$work/killed' '$work/data' gftm.epochs=6 main.epochs=6 hftdn.epochs=6" \
    >> "$work/killed.log" 2>&1 &
  group=$!
  finished=0
  while [ "$(date +%s%3N)" -lt $deadline ]; do
    if ! kill -0 "$group" 2>/dev/null; then finished=1; break; fi
    sleep 0.02
  done
  if [ $finished = 0 ]; then
    kill -KILL -- "-$group" 2>/dev/null || true
    wait "$group" 2>/dev/null || true
    point=$(resume_point "$work/killed")
    case $point in
      *-step-*) kills=$((kills + 1)); echo "kill $kills after ${delay_ms} ms: mid-phase, resumes from $point" ;;
      *) echo "(a kill after ${delay_ms} ms landed outside a phase's training: $point; not counted)" ;;
    esac
    continue
  fi
  wait "$group" || { tail -n 30 "$work/killed.log"; fail "a resumed run failed"; }
  [ -f "$work/killed/final.ckpt" ] || fail "finished without final.ckpt"
  got=$(params_of "$work/killed/final.ckpt")
  [ "$got" = "$expected" ] || fail "after $kills kills params_sha256=$got, expected $expected"
  echo "finished after $kills kills: params_sha256 bit-identical to the uninterrupted run"
  if [ $kills -ge "$kills_wanted" ]; then break; fi
  rm -rf "$work/killed"  # too few kills landed: start a new interrupted run
done

# SIGUSR1 to mpirun: the ranks checkpoint at the next step boundary and exit 0.
"${MPIRUN[@]}" "$UNIPLANNER_BIN" train --config "$UNIPLANNER_SOURCE_DIR/launch/configs/quickstart.yaml" \
  "${TINY_OVERRIDES[@]}" run_dir="$work/signalled" data.dir="$work/data" > "$work/signalled.log" 2>&1 &
mpirun_pid=$!
sleep "$(echo "$reference_seconds / 2" | bc -l)"
kill -USR1 "$mpirun_pid" 2>/dev/null || true
if wait "$mpirun_pid"; then
  if grep -q "stop requested: checkpointed" "$work/signalled.log"; then
    echo "SIGUSR1: checkpointed at $(resume_point "$work/signalled") and exited 0"
  elif [ -f "$work/signalled/final.ckpt" ]; then
    echo "SIGUSR1 arrived after the run had finished (no stop to test this time)"
  else
    cat "$work/signalled.log"; fail "SIGUSR1: exit 0 without a checkpoint"
  fi
else
  cat "$work/signalled.log"; fail "SIGUSR1 did not lead to exit 0"
fi
tiny_train "$work/signalled" "$work/data" > "$work/signalled_resume.log" 2>&1 || fail "resume after SIGUSR1 failed"
[ "$(params_of "$work/signalled/final.ckpt")" = "$expected" ] || fail "resume after SIGUSR1 is not bit-identical"
echo "kill-and-resume: OK ($kills SIGKILLs over $attempts starts, plus SIGUSR1)"
