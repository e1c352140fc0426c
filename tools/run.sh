#!/usr/bin/env bash
# The README's main-job command: install missing packages, build, run the default case: the
# paper's tunnel excavation in bedded rock (cases/tunnel/theta45_lambda1.toml, issue 6).
# Usage: tools/run.sh [CASE.toml] [stratum run options...]
#   tools/run.sh                         -> out/theta45_lambda1/
#   tools/run.sh --out DIR --quiet       -> the default case with options
#   tools/run.sh cases/default.toml      -> the Brazilian calibration curve of the basic rock
#   tools/run.sh cases/ucs/phyllite.toml
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/build.sh" release
case_file=$root/cases/tunnel/theta45_lambda1.toml
if [[ $# -gt 0 && $1 != -* ]]; then
  case_file=$1
  shift
fi
exec "$root/build/release/tools/stratum/stratum" run "$case_file" "$@"
