#!/usr/bin/env bash
# The test command (README): installs what is missing, builds into build/, runs every ctest label.
#   tests/run_tests.sh            all tests
#   tests/run_tests.sh -L unit    extra arguments go to ctest
set -euo pipefail
cd "$(dirname "$0")/.."
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
launch/scripts/setup.sh
cd build
ctest --output-on-failure --timeout 900 -j2 "$@"
