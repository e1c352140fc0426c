#!/usr/bin/env bash
# The README's test command: install missing packages, build, run the default test suite
# (every ctest label except `slow`). Extra arguments go to ctest, e.g. `tools/test.sh -L verification`.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/build.sh" release
cd "$root/build/release"
# ctest runs two test programs at once on two cores; OpenMP threads that spin while waiting would
# then steal each other's core (measured: 6x slower), so waiting threads sleep.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
ctest --output-on-failure -LE slow -j "$(nproc)" "$@"
