#!/usr/bin/env bash
# interrupt.sh OUTDIR [SIGNAL] -- COMMAND...: send SIGNAL (default INT, as Ctrl-C) to a running command
# after it has started simulating; it must exit non-zero, say it was interrupted, leave a checkpoint
# and no report behind. For HUP, a run started with SIGHUP ignored (nohup) must keep running.
set -u
outdir=$1
signal=INT
if [ "$2" != "--" ]; then signal=$2; shift; fi
shift 2
fail() { echo "FAIL: $*"; exit 1; }
start() {  # start LOG: runs the command in the background, returns once it simulates
  "$@" >"$log" 2>&1 &
  pid=$!
  for _ in $(seq 100); do grep -q "simulating" "$log" && break; sleep 0.1; done
  sleep 0.5
}
rm -rf "$outdir"
log=$(mktemp)
start "$@"
kill -"$signal" "$pid"
wait "$pid"
rc=$?
cat "$log"
if [ "$rc" -eq 0 ]; then fail "exit code 0 after SIG$signal"; fi
grep -q "interrupted" "$log" || fail "no 'interrupted' message after SIG$signal"
find "$outdir" -name manifest.json | grep -q . || fail "no checkpoint after SIG$signal"
if find "$outdir" -name 'report.*' -o -name 'particles.h5' | grep -q .; then fail "partial output"; fi
if [ "$signal" = HUP ]; then
  rm -rf "$outdir"
  start nohup "$@"
  kill -HUP "$pid"
  sleep 1
  kill -0 "$pid" 2>/dev/null || { cat "$log"; fail "a run under nohup stopped on SIGHUP"; }
  kill -INT "$pid"
  wait "$pid"
fi
rm -f "$log"
exit 0
