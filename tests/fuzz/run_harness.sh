#!/usr/bin/env bash
# run_harness.sh HARNESS WORK_CORPUS SEED_CORPUS SECONDS [libFuzzer options...]: runs one libFuzzer harness
# for SECONDS over the seeds (read only) and its growing work corpus, then prints one summary line:
# "fuzz <name>: <runs> runs in <s> s (<rate> exec/s), corpus <n> inputs, 0 crashes". A crash leaves its
# input (crash-*, timeout-*, oom-*) in the work corpus's folder and fails with libFuzzer's report.
set -uo pipefail
harness="$1"; work="$2"; seeds="$3"; seconds="$4"; shift 4
name=$(basename "$harness")
# FUZZ_FRESH=1 (CI's smoke runs): start the work corpus empty, so a run replays only the seeds, not every
# input earlier runs kept (libFuzzer replays the whole corpus before its time limit starts counting).
[ "${FUZZ_FRESH:-0}" = 1 ] && rm -rf "$work"
mkdir -p "$work"
log=$(mktemp)
"$harness" -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$(dirname "$work")/$name-" "$@" "$work" "$seeds" > "$log" 2>&1
rc=$?
runs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$')
rate=$(grep -Eo 'stat::average_exec_per_sec: *[0-9]+' "$log" | grep -Eo '[0-9]+$')
if [ "$rc" -ne 0 ]; then
  grep -E 'ERROR|SUMMARY|==[0-9]+==|uncaught|Test unit written|deadly signal|#[0-9]+ 0x' "$log" | head -40
  echo "fuzz $name: FAILED (exit $rc) after ${runs:-?} runs"
  rm -f "$log"
  exit 1
fi
echo "fuzz $name: ${runs:-0} runs in $seconds s (${rate:-0} exec/s), corpus $(ls "$work" | wc -l) inputs, 0 crashes"
rm -f "$log"
