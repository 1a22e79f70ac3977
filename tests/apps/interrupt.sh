#!/usr/bin/env bash
# interrupt.sh OUTDIR -- COMMAND...: Ctrl-C (SIGINT) a running command after it has started
# simulating; it must exit non-zero, say it was interrupted, and leave no report behind.
set -u
outdir=$1
shift 2
rm -rf "$outdir"
log=$(mktemp)
"$@" >"$log" 2>&1 &
pid=$!
for _ in $(seq 100); do grep -q "simulating" "$log" && break; sleep 0.1; done
sleep 0.5
kill -INT "$pid"
wait "$pid"
rc=$?
cat "$log"
if [ "$rc" -eq 0 ]; then echo "FAIL: exit code 0 after SIGINT"; exit 1; fi
grep -q "interrupted" "$log" || { echo "FAIL: no 'interrupted' message"; exit 1; }
if find "$outdir" -name 'report.*' -o -name 'particles.h5' | grep -q .; then echo "FAIL: partial output"; exit 1; fi
exit 0
