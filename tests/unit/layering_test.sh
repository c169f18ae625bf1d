#!/usr/bin/env bash
# The layering of the rooms, checked on every #include of the sources:
#   core/tensor < geometry < data < nn < optim < model < dictionary < world < simulation
#   (inside core/simulation: scenario < agents < metrics < planning_stack < planners < its files)
#   < storage < dist < phases < launch;
# a folder includes only itself and folders before it, dist/ includes only core/tensor of core,
# and no file outside dist/*.cpp (tests included) includes the MPI header. It proves it can fail: each kind of bad
# include, planted in a temporary copy of the sources, must be reported.
set -euo pipefail
source_dir=${UNIPLANNER_SOURCE_DIR:?}

# check_layering ROOT: prints one line per bad include (file:line: why) and fails if there is any.
check_layering() {
  local root=$1
  (cd "$root" && find core storage dist phases launch tests -type f \( -name '*.h' -o -name '*.cpp' \) | sort |
    xargs awk '
      function room(path,    parts, n) {
        n = split(path, parts, "/")
        if (parts[1] != "core") return (n > 1 && parts[1] ~ /^(storage|dist|phases|launch)$/) ? parts[1] : ""
        if (parts[2] != "simulation") return (n > 2) ? parts[2] : "core (loose file)"
        if (n > 3) return "simulation/" parts[3]
        return "simulation"
      }
      BEGIN {
        order = "tensor geometry data nn optim model dictionary world simulation/scenario simulation/agents " \
                "simulation/metrics simulation/planning_stack simulation/planners simulation storage dist phases launch"
        n = split(order, rooms, " ")
        for (i = 1; i <= n; ++i) rank[rooms[i]] = i
        bad = 0
      }
      FNR == 1 { from = FILENAME ~ /^tests\// ? "tests" : room(FILENAME) }
      FNR == 1 && from != "tests" && !(from in rank) {
        printf "%s: in \"%s\", which is not a room of the layering (add it to the order)\n", FILENAME, from
        bad = 1
      }
      /^[ \t]*#[ \t]*include[ \t]*[<"]mpi\.h[>"]/ && !(FILENAME ~ /^dist\/[^\/]*\.cpp$/) {
        printf "%s:%d: includes the MPI header; MPI is only in dist/*.cpp\n", FILENAME, FNR
        bad = 1
      }
      from != "tests" && /^[ \t]*#[ \t]*include[ \t]*"/ {
        target = $0
        sub(/^[^"]*"/, "", target)
        sub(/".*$/, "", target)
        to = room(target)
        if (to == "") next  # a system or generated header (waymo_scenario.pb.h)
        if (!(to in rank)) {
          printf "%s:%d: includes %s, in \"%s\", which is not a room of the layering\n", FILENAME, FNR, target, to
          bad = 1
        } else if (rank[to] > rank[from]) {
          printf "%s:%d: %s includes %s from %s, a room above it\n", FILENAME, FNR, from, target, to
          bad = 1
        } else if (from == "dist" && to != "dist" && to != "tensor") {
          printf "%s:%d: dist includes %s from %s; of core it uses only core/tensor\n", FILENAME, FNR, target, to
          bad = 1
        }
      }
      END { exit bad }')
}

echo "--- the sources"
check_layering "$source_dir"

# copy_with FILE LINE: a copy of the sources in $work/copy with LINE added to FILE (created if new).
work=$(mktemp -d /tmp/uniplanner_layering.XXXXXX)
trap 'rm -rf "$work"' EXIT
copy_with() {
  rm -rf "$work/copy"
  mkdir "$work/copy"
  (cd "$source_dir" && find core storage dist phases launch tests -type f \( -name '*.h' -o -name '*.cpp' \) \
    -exec cp --parents -t "$work/copy/" {} +)
  mkdir -p "$(dirname "$work/copy/$1")"
  echo "$2" >> "$work/copy/$1"
}
# plant FILE LINE EXPECTED: the check must fail on the copy, naming EXPECTED.
plant() {
  local file=$1 line=$2 expected=$3 out
  copy_with "$file" "$line"
  if out=$(check_layering "$work/copy"); then
    echo "FAIL: '$line' in $file was not reported" >&2
    exit 1
  fi
  grep -qF "$expected" <<< "$out" || { echo "FAIL: '$line' in $file: expected '$expected', got: $out" >&2; exit 1; }
  echo "reported: $out"
}
# accept FILE LINE: the check must pass on the copy.
accept() {
  local out
  copy_with "$1" "$2"
  out=$(check_layering "$work/copy") || { echo "FAIL: '$2' in $1 was refused: $out" >&2; exit 1; }
  echo "accepted: $2 in $1"
}
mpi=mpi.h  # spelled apart, so that a grep for the include finds only dist/*.cpp
tensor_file=$(cd "$source_dir" && ls core/tensor/*.h | head -1)
plant "$tensor_file" '#include "phases/coordinator.h"' \
  "tensor includes phases/coordinator.h from phases, a room above it"
plant "$tensor_file" '#include "core/model/gftm.h"' "tensor includes core/model/gftm.h from model, a room above it"
plant storage/shard.h '#include "dist/communicator.h"' "storage includes dist/communicator.h from dist, a room above it"
plant dist/communicator.h '#include "core/model/gftm.h"' \
  "dist includes core/model/gftm.h from model; of core it uses only core/tensor"
plant phases/coordinator.h "#include <${mpi}>" "phases/coordinator.h:"
plant dist/communicator.h "#include <${mpi}>" "dist/communicator.h:"
plant tests/common/golden.h '#include "mpi.h"' "tests/common/golden.h:"
sim_file=$(cd "$source_dir" && ls core/simulation/scenario/*.h | head -1)
plant "$sim_file" '#include "core/simulation/planners/planner.h"' \
  "simulation/scenario includes core/simulation/planners/planner.h from simulation/planners, a room above it"
plant core/tensor/tensor.h '#include "core/newroom/x.h"' 'which is not a room of the layering'
accept core/geometry/planted.h '#include "core/tensor/tensor.h"'  # core/geometry/ is a room, above tensor
plant core/geometry/planted.h '#include "core/data/scene.h"' \
  "geometry includes core/data/scene.h from data, a room above it"
accept dist/planted.cpp "#include <${mpi}>"
echo "PASS: the layering holds, and every planted bad include is reported"
