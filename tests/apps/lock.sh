#!/usr/bin/env bash
# lock.sh OUTDIR -- COMMAND...: while one run writes into OUTDIR, a second run into the same
# directory fails at once naming the first (pid, command) and writes nothing; once the first has
# been killed (SIGKILL: no clean-up), a new run into that directory is not blocked.
set -u
out=$1
shift 2
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$out"
mkdir -p "$out"
"$@" --set run.duration=1e7 --output "$out/o" >"$out/first.log" 2>&1 &
pid=$!
for _ in $(seq 100); do grep -q "simulating" "$out/first.log" && break; sleep 0.1; done
grep -q "simulating" "$out/first.log" || { kill -KILL "$pid"; cat "$out/first.log"; fail "first run did not start"; }
start=$(date +%s)
"$@" --set run.duration=1e7 --output "$out/o" >"$out/second.log" 2>&1
rc=$?
cat "$out/second.log"
[ $(($(date +%s) - start)) -le 5 ] || { kill -KILL "$pid"; fail "the second run did not fail at once"; }
kill -0 "$pid" 2>/dev/null || fail "the first run stopped"
kill -KILL "$pid"
wait "$pid" 2>/dev/null
[ "$rc" -ne 0 ] || fail "the second run exited 0"
grep -q "is in use by another run (pid $pid, host .*command .*--output $out/o" "$out/second.log" ||
  fail "the message does not name the first run (pid $pid and its command)"
grep -q "simulating" "$out/second.log" && fail "the second run started simulating"
# The dead run's lock file is still there; it must not block.
"$@" --set run.equilibration=10 --set run.duration=90 --output "$out/o" >"$out/third.log" 2>&1 ||
  { cat "$out/third.log"; fail "a run after the killed one was refused"; }
echo "lock: second run refused naming the first; a dead run's lock does not block"
exit 0
