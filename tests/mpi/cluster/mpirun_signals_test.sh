#!/usr/bin/env bash
# What cluster/README.md says about signals to Open MPI's mpirun, checked on the installed version
# with a rank that logs the signals it gets and keeps running:
#   SIGUSR1 to mpirun reaches the rank at once, and mpirun keeps running (the clean stop);
#   SIGTERM to mpirun: the rank gets SIGCONT at once, SIGTERM only odls_base_sigkill_timeout
#   seconds later, then it is killed and mpirun exits 1 (why the batch script never forwards TERM).
set -euo pipefail
work=$(mktemp -d /tmp/uniplanner_mpirun_signals.XXXXXX)
trap 'rm -rf "$work"' EXIT
timeout_seconds=3
now() { date +%s.%N; }
fail() { echo "FAIL: $*" >&2; exit 1; }

# start_rank: mpirun with one rank that appends "SIGNAL TIME" to $work/signals for USR1, CONT, TERM.
start_rank() {
  : > "$work/signals"
  OMPI_MCA_odls_base_sigkill_timeout=$timeout_seconds mpirun -np 1 --allow-run-as-root bash -c "
    for s in USR1 CONT TERM; do trap \"echo \$s \\\$(date +%s.%N) >> '$work/signals'\" \$s; done
    echo ready >> '$work/signals'
    for i in \$(seq 600); do sleep 0.05; done" > "$work/mpirun.log" 2>&1 &
  mpirun_pid=$!
  for _ in $(seq 200); do grep -q ready "$work/signals" && return 0; sleep 0.05; done
  fail "the rank did not start within 10 s"
}
signal_time() { sed -n "s/^$1 //p" "$work/signals" | head -n 1; }
await_signal() { for _ in $(seq 200); do [ -n "$(signal_time "$1")" ] && return 0; sleep 0.05; done; return 1; }

start_rank
sent=$(now)
kill -USR1 "$mpirun_pid"
await_signal USR1 || fail "SIGUSR1 to mpirun did not reach the rank within 10 s"
kill -0 "$mpirun_pid" || fail "mpirun ended after SIGUSR1"
echo "SIGUSR1 to mpirun: at the rank after $(echo "$(signal_time USR1) - $sent" | bc) s; mpirun still running"
kill -KILL "$mpirun_pid"; wait "$mpirun_pid" 2>/dev/null || true

start_rank
sent=$(now)
kill -TERM "$mpirun_pid"
status=0
wait "$mpirun_pid" || status=$?
ended=$(now)
await_signal CONT || fail "the rank got no SIGCONT after SIGTERM to mpirun"
await_signal TERM || fail "the rank got no SIGTERM after SIGTERM to mpirun"
term_delay=$(echo "$(signal_time TERM) - $sent" | bc)
echo "SIGTERM to mpirun (odls_base_sigkill_timeout=$timeout_seconds): SIGCONT after" \
  "$(echo "$(signal_time CONT) - $sent" | bc) s, SIGTERM after $term_delay s, mpirun exit $status after" \
  "$(echo "$ended - $sent" | bc) s"
[ "$(echo "$term_delay >= $timeout_seconds - 0.5" | bc)" = 1 ] || fail "SIGTERM reached the rank before the timeout"
[ "$status" = 1 ] || fail "mpirun exited $status after SIGTERM, expected 1"
