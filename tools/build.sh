#!/usr/bin/env bash
# Installs missing Debian packages and builds the release preset (incremental after the first time).
# Usage: tools/build.sh [preset]     (default: release)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
preset=${1:-release}
"$root/tools/install_deps.sh"
cd "$root"
if [[ ! -f "build/$preset/CMakeCache.txt" ]]; then
  cmake --preset "$preset" >/dev/null
fi
cmake --build --preset "$preset" -j "$(nproc)"
