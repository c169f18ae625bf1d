# A one-node Slurm for the cluster tests, started only when the machine has none. Source it, then
#   slurm_start DIR   # a usable Slurm afterwards (SLURM_CONF exported), or returns 77 with the reason
#   slurm_stop        # stops what slurm_start started (nothing when the machine's own Slurm is used)
# The test's Slurm is munged, slurmctld and slurmd run as root with a generated slurm.conf; keys,
# sockets, state, spool and logs live in DIR. Everything listens on and talks to 127.0.0.1 only.
SLURM_STARTED_PIDS=()

# slurm_unavailable REASON: why this machine cannot run the test's Slurm (the test then skips).
slurm_unavailable() {
  echo "SKIP: cannot start a one-node Slurm on this machine: $*" >&2
  return 77
}

# A TCP port on 127.0.0.1 that nothing listens on (bounded: 50 tries).
free_loopback_port() {
  local port tries
  for tries in $(seq 50); do
    port=$((20000 + RANDOM % 30000))
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then echo "$port"; return 0; fi
  done
  return 1
}

write_slurm_conf() {
  local dir=$1 node=$2 cpus=$3 ctld_port=$4 slurmd_port=$5
  cat > "$dir/slurm.conf" <<EOF
ClusterName=uniplanner-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  : > "$dir/plugstack.conf"
}

# wait_until SECONDS COMMAND...: polls COMMAND every 0.5 s; fails after SECONDS.
wait_until() {
  local deadline=$(( $(date +%s) + $1 ))
  shift
  until "$@" > /dev/null 2>&1; do
    [ "$(date +%s)" -lt $deadline ] || return 1
    sleep 0.5
  done
}

node_idle() { sinfo -h -N -o %t | grep -qx idle; }

slurm_start() {
  local dir=$1
  if sinfo -h > /dev/null 2>&1; then
    echo "using this machine's Slurm"
    return 0
  fi
  for tool in munged slurmctld slurmd sbatch scontrol; do
    command -v "$tool" > /dev/null || { slurm_unavailable "$tool not installed (launch/scripts/setup.sh installs slurm-wlm and munge)"; return; }
  done
  [ "$(id -u)" = 0 ] || { slurm_unavailable "slurmd must run as root to start jobs as the submitting user"; return; }
  mkdir -p "$dir/state" "$dir/spool"
  local node ctld_port slurmd_port
  node=$(hostname -s)
  ctld_port=$(free_loopback_port) && slurmd_port=$(free_loopback_port) || { slurm_unavailable "no free port on 127.0.0.1"; return; }
  write_slurm_conf "$dir" "$node" "$(getconf _NPROCESSORS_ONLN)" "$ctld_port" "$slurmd_port"
  export SLURM_CONF=$dir/slurm.conf

  dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none && chmod 400 "$dir/munge.key"
  munged --force --key-file="$dir/munge.key" --socket="$dir/munge.socket" --pid-file="$dir/munged.pid" \
    --log-file="$dir/munged.log" --seed-file="$dir/munged.seed" \
    || { slurm_unavailable "munged did not start: $(tail -n 3 "$dir/munged.log" 2>/dev/null)"; return; }
  SLURM_STARTED_PIDS+=("$(cat "$dir/munged.pid")")
  slurmctld -D -i -f "$SLURM_CONF" > "$dir/slurmctld.out" 2>&1 &
  SLURM_STARTED_PIDS+=($!)
  slurmd -D -N "$node" -f "$SLURM_CONF" > "$dir/slurmd.out" 2>&1 &
  SLURM_STARTED_PIDS+=($!)
  if ! wait_until 60 node_idle; then
    tail -n 5 "$dir/slurmctld.log" "$dir/slurmd.log" "$dir/slurmctld.out" "$dir/slurmd.out" >&2 2>/dev/null
    slurm_stop
    slurm_unavailable "slurmctld and slurmd did not bring node $node to idle within 60 s (logs above)"
    return
  fi
  echo "one-node Slurm up: node $node, $(getconf _NPROCESSORS_ONLN) CPUs, slurmctld on 127.0.0.1:$ctld_port, state in $dir"
}

slurm_stop() {
  local pid
  for pid in "${SLURM_STARTED_PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${SLURM_STARTED_PIDS[@]}"; do
    for _ in $(seq 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  SLURM_STARTED_PIDS=()
}
