#!/usr/bin/env bash
# expect_exit.sh CODE REGEX -- command...: passes when the command exits with CODE and, for CODE 2
# (bad input), prints exactly one line on stderr that matches REGEX.
# expect_exit.sh CODE REGEX --needs PATH -- command...: the same, but skipped (exit 77, one line) when PATH
# (third-party data outside the repository, ../shared/data) does not exist.
set -u
code="$1"; regex="$2"; shift 2
if [ "$1" = "--needs" ]; then
  if [ ! -e "$2" ]; then echo "skipped: needs $2 (third-party data, not in the repository)"; exit 77; fi
  shift 2
fi
shift
err=$(mktemp)
timeout 60 "$@" >/dev/null 2>"$err"
rc=$?
lines=$(wc -l < "$err")
msg=$(cat "$err"); rm -f "$err"
if [ "$rc" -ne "$code" ]; then echo "expected exit $code, got $rc; stderr: $msg"; exit 1; fi
if [ "$code" -eq 2 ]; then
  [ "$lines" -eq 1 ] || { echo "expected one line on stderr, got $lines: $msg"; exit 1; }
  echo "$msg" | grep -Eq -- "$regex" || { echo "stderr '$msg' does not match '$regex'"; exit 1; }
fi
echo "ok: exit $rc ${msg}"
