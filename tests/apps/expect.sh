#!/usr/bin/env bash
# expect.sh CODE REGEX [--absent PATH] -- COMMAND...
# Runs COMMAND, passes when it exits with CODE and its combined output matches the extended REGEX
# (and PATH, if given, does not exist afterwards: nothing half-written).
set -u
code=$1 regex=$2
shift 2
absent=""
if [ "$1" = "--absent" ]; then absent=$2; shift 2; fi
[ "$1" = "--" ] && shift
out=$("$@" 2>&1)
rc=$?
echo "$out" | tail -n 40
if [ "$rc" -ne "$code" ]; then echo "FAIL: exit code $rc, expected $code"; exit 1; fi
if ! echo "$out" | grep -Eq -- "$regex"; then echo "FAIL: output does not match /$regex/"; exit 1; fi
if [ -n "$absent" ] && [ -e "$absent" ]; then echo "FAIL: $absent exists"; exit 1; fi
exit 0
