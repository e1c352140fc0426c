#!/usr/bin/env bash
# The README's test command: install missing packages, build, run the default test suite
# (every ctest label except `slow`). Extra arguments go to ctest, e.g. `tools/test.sh -L verification`.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/build.sh" release
cd "$root/build/release"
ctest --output-on-failure -LE slow -j "$(nproc)" "$@"
