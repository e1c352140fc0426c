#!/usr/bin/env bash
# The README's main-job command: install missing packages, build, run the default case.
# Usage: tools/run.sh [CASE.toml] [stratum run options...]   (default case: cases/default.toml)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/build.sh" release
case_file=${1:-$root/cases/default.toml}
shift || true
exec "$root/build/release/tools/stratum/stratum" run "$case_file" "$@"
