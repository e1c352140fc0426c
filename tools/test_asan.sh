#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (issue 9): builds the
# `asan` preset (build/asan: RelWithDebInfo, -fsanitize=address,undefined, every UB report fatal)
# and runs every ctest label except `slow`, like tools/test.sh does for the release build.
# Usage: tools/test_asan.sh [ctest arguments]      e.g. tools/test_asan.sh -L robustness
# Too slow for the default CI run (the sanitized build alone took over an hour on a shared 2-core
# machine); `tools/test_asan.sh -L robustness` is the subset for CI.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/tools/install_deps.sh"
cd "$root"
if [[ ! -f build/asan/CMakeCache.txt ]]; then
  cmake --preset asan >/dev/null
fi
cmake --build --preset asan -j "$(nproc)"
# Every finding fails the test that made it: ASan stops at the first error (exit 1, never the
# driver's error status 2, so the bad-input tests see it too), UBSan aborts (the preset builds with
# -fno-sanitize-recover), LeakSanitizer reports leaks at exit. No suppressions are needed so far;
# should a system library need one, put it in a file and add it to LSAN_OPTIONS with its reason.
# One exception: tests/driver/test_mpi_sweep.cpp gives its mpirun ranks detect_leaks=0 (Open MPI's
# own allocations at MPI_Finalize, which no suppression can match; reason there); its serial runs
# and every other stratum process keep leak detection.
# allocator_may_return_null=1: a damaged HDF5 file (tests/driver/test_corrupt_files.cpp) makes the
# HDF5 library ask malloc for a size read from the damaged metadata (e.g. 0x5a00000110 bytes);
# glibc returns NULL and HDF5 reports an error, which the test checks; ASan by default aborts
# instead, which would report the allocator policy, not a bug.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
# As in tools/test.sh: two test programs share two cores, so waiting OpenMP threads sleep.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
cd build/asan
ctest --output-on-failure -LE slow -j "$(nproc)" "$@"
