#!/usr/bin/env bash
# scripts/fuzz.sh [SECONDS] [HARNESS...]: runs every libFuzzer harness (or the ones named, e.g. mesh_ply)
# for SECONDS each (default 600), two at a time (the machine's cores), under ASan and UBSan, and prints one
# line each: runs, executions per second, corpus size, crashes. The table goes to
# build-sanitize/fuzz/report.txt; a crash's input to build-sanitize/fuzz/<harness>-crash-*.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-600}"
[ $# -gt 0 ] && shift
FUZZ_SECONDS="$seconds" scripts/sanitize.sh -N > /dev/null   # configure and build only
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(mesh_obj mesh_stl mesh_ply cloud_pcd cloud_ply image_png image_jpeg yaml_hand yaml_arm yaml_camera
             yaml_registry yaml_reach_scene yaml_run_scene yaml_eval json_intent json_grasps csv_posture)
fi
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
report=build-sanitize/fuzz/report.txt
mkdir -p build-sanitize/fuzz
: > "$report"
printf '%s\n' "${harnesses[@]}" | xargs -P "$(nproc)" -I{} bash -c \
  "tests/fuzz/run_harness.sh build-sanitize/fuzz/fuzz_{} build-sanitize/fuzz/corpus/{} tests/fuzz/corpus/{} $seconds | tee -a $report"
echo "fuzz: report in $report"
! grep -q FAILED "$report"
