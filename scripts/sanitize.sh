#!/usr/bin/env bash
# The instrumented build (docs/RELIABILITY.md): clang with AddressSanitizer, UndefinedBehaviorSanitizer
# (float-cast-overflow included, every finding fatal) and libFuzzer's coverage, into build-sanitize/.
# Runs the module tests that run under it (core, hand, planning, reach, the cloud reader) and each fuzz
# harness for FUZZ_SECONDS (default 10) on its corpus. `scripts/fuzz.sh` runs the harnesses for longer.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --packages-only
export CCACHE_BASEDIR="$PWD"  # cache hits across clones
FUZZ_SECONDS="${FUZZ_SECONDS:-10}"
if [ ! -f build-sanitize/build.ninja ]; then
  CC=clang CXX=clang++ cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Debug \
    -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" -DCMAKE_C_FLAGS_DEBUG="-O1 -g" \
    -DEIGENGRASP_FUZZ=ON -DEIGENGRASP_BUILD_BENCH=OFF > /dev/null
fi
cmake -S . -B build-sanitize -DEIGENGRASP_FUZZ_SECONDS="$FUZZ_SECONDS" > /dev/null
cmake --build build-sanitize -j "$(nproc)"
cd build-sanitize
# LeakSanitizer on; a library's own allocator returning null is reported as an error, not an abort.
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/../tests/lsan.supp:print_suppressions=0"
ctest -j "$(nproc)" --output-on-failure "$@"
