#!/usr/bin/env bash
# The README's main-job command: install missing packages, build, run the default case.
# Usage: tools/run.sh [CASE.toml] [stratum run options...]   (default case: cases/default.toml)
#   tools/run.sh                         -> out/default/
#   tools/run.sh --out DIR --quiet       -> the default case with options
#   tools/run.sh cases/ucs/phyllite.toml
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/build.sh" release
case_file=$root/cases/default.toml
if [[ $# -gt 0 && $1 != -* ]]; then
  case_file=$1
  shift
fi
exec "$root/build/release/tools/stratum/stratum" run "$case_file" "$@"
