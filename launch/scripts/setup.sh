#!/usr/bin/env bash
# Installs the Debian packages uniplanner needs, then builds into build/. Idempotent: a second run
# installs nothing new and rebuilds only what changed.
#   launch/scripts/setup.sh              every package and every target (the test command)
#   launch/scripts/setup.sh uniplanner   only what the program needs: its build packages and the
#                                        `uniplanner` target (the main job, run_quickstart.sh)
#   UNIPLANNER_SKIP_APT=1 ...setup.sh    build only (packages already present)
# Each stage prints a timed line; the build prints one line per compiled file ("[ 42%] ...").
set -euo pipefail
cd "$(dirname "$0")/../.."
targets=("$@")

build_packages=(
  build-essential cmake git pkg-config
  libeigen3-dev            # tensors and GEMM (the native model)
  libopenmpi-dev openmpi-bin  # data-parallel training
  libcereal-dev            # checkpoints and dictionary files
  libspdlog-dev libfmt-dev # logging
  libgtest-dev libgmock-dev  # tests (CMake looks for them when it configures, even for one target)
  libcli11-dev             # the uniplanner command line
  libyaml-cpp-dev          # YAML configs
  nlohmann-json3-dev       # safetensors headers (JSON)
  zlib1g-dev               # npz (zip deflate) and CRC32
  libisal-dev              # Intel ISA-L crc32_gzip_refl: the shards' CRC-32 (zlib's values) at PCLMUL speed
  libssl-dev               # SHA-256 of checkpoint payloads
  libblosc-dev             # Lyft zarr chunks (blosc-LZ4)
  libprotobuf-dev protobuf-compiler  # Waymo Scenario records
)
test_packages=(
  python3-numpy python3-torch python3-sklearn python3-scipy  # reference scripts (parity, goldens, benchmarks)
  libopenblas0-pthread     # an optimised BLAS for python3-torch: without it torch runs netlib BLAS (~1.5 GFLOP/s), an unfair baseline
  clang libclang-rt-14-dev # libFuzzer for the reader fuzzers
  clang-format             # the format check (tests/unit/format_test.sh, clang-format 14)
  slurm-wlm munge          # the Slurm test's one-node cluster (preemption, requeue, resume of cluster/uniplanner.sbatch)
)
packages=("${build_packages[@]}")
if [ ${#targets[@]} -eq 0 ]; then packages+=("${test_packages[@]}"); fi

started=$(date +%s)
stage() { echo "[setup +$(( $(date +%s) - started ))s] $*"; }

need_install=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need_install+=("$p")
done
if [ "${UNIPLANNER_SKIP_APT:-0}" != 1 ] && [ ${#need_install[@]} -gt 0 ]; then
  stage "installing ${#need_install[@]} of ${#packages[@]} Debian packages: ${need_install[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${need_install[@]}"
elif [ ${#need_install[@]} -gt 0 ]; then
  stage "Debian packages: ${#need_install[@]} missing, not installed (UNIPLANNER_SKIP_APT=1): ${need_install[*]}"
else
  stage "Debian packages: all ${#packages[@]} present"
fi

stage "configuring build/ (CMake, Release)"
mkdir -p build
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >build/cmake.log 2>&1 || { cat build/cmake.log; exit 1; }
target_args=()
for t in "${targets[@]}"; do target_args+=(--target "$t"); done
stage "building ${targets[*]:-every target} with $(nproc) jobs"
cmake --build build -j"$(nproc)" "${target_args[@]}"
stage "build done"
