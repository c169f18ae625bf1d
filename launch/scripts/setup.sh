#!/usr/bin/env bash
# Installs every Debian package that uniplanner's build, tests and benchmarks need, then builds
# into build/. Idempotent: a second run installs nothing new and rebuilds only what changed.
#   launch/scripts/setup.sh            install + configure + build
#   UNIPLANNER_SKIP_APT=1 ...setup.sh  build only (packages already present)
set -euo pipefail
cd "$(dirname "$0")/../.."

packages=(
  build-essential cmake git pkg-config
  libeigen3-dev            # tensors and GEMM (the native model)
  libopenmpi-dev openmpi-bin  # data-parallel training
  libcereal-dev            # checkpoints and dictionary files
  libspdlog-dev libfmt-dev # logging
  libgtest-dev libgmock-dev  # tests
  libcli11-dev             # the uniplanner command line
  libyaml-cpp-dev          # YAML configs
  nlohmann-json3-dev       # safetensors headers (JSON)
  zlib1g-dev               # npz (zip deflate) and CRC32
  libisal-dev              # Intel ISA-L crc32_gzip_refl: the shards' CRC-32 (zlib's values) at PCLMUL speed
  libssl-dev               # SHA-256 of checkpoint payloads
  libblosc-dev             # Lyft zarr chunks (blosc-LZ4)
  libprotobuf-dev protobuf-compiler  # Waymo Scenario records
  python3-numpy python3-torch python3-sklearn python3-scipy  # reference scripts (parity, goldens, benchmarks)
  libopenblas0-pthread     # an optimised BLAS for python3-torch: without it torch runs netlib BLAS (~1.5 GFLOP/s), an unfair baseline
  clang libclang-rt-14-dev # libFuzzer for the reader fuzzers
  slurm-wlm munge          # the Slurm test's one-node cluster (preemption, requeue, resume of cluster/uniplanner.sbatch)
)

need_install=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need_install+=("$p")
done
if [ "${UNIPLANNER_SKIP_APT:-0}" != 1 ] && [ ${#need_install[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update
  apt-get install -y --no-install-recommends "${need_install[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
