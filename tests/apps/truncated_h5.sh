#!/usr/bin/env bash
# truncated_h5.sh OUTDIR -- SIMULATE COMPARE ARGS...: a truncated HDF5 input (an initial-state trajectory,
# a checkpoint on --resume) is refused with exit 2 and the workbench's message naming the file, without
# the HDF5 library's diagnostics stack in front of it.
set -u
out=$1
shift 2
simulate=$1 compare=$2
shift 2
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
expect_refusal() {  # expect_refusal LOG MESSAGE COMMAND...
  local log=$1 message=$2
  shift 2
  "$@" >"$log" 2>&1
  local rc=$?
  cat "$log"
  [ "$rc" -eq 2 ] || fail "exit code $rc, expected 2: $*"
  grep -q "$message" "$log" || fail "no '$message' in the output"
  grep -q "HDF5-DIAG" "$log" && fail "HDF5 library diagnostics printed"
  return 0
}
"$simulate" "$@" --set run.trajectory_interval=10 --output "$out/first" >"$out/first.log" 2>&1 ||
  { cat "$out/first.log"; fail "simulate failed"; }
head -c 3000 "$out/first/leidenfrost/trajectory.h5" >"$out/truncated.h5"
expect_refusal "$out/initial.log" "cannot open H5MD file $out/truncated.h5" \
  "$simulate" "$@" --set initial.type=file --set "initial.file=\"$out/truncated.h5\"" --output "$out/second"

"$compare" "$@" --output "$out/stopped" --stop-at 500 >"$out/stop.log" 2>&1
grep -q "interrupted" "$out/stop.log" || { cat "$out/stop.log"; fail "no checkpoint written"; }
engine=$(ls "$out"/stopped/leidenfrost/checkpoint/engine-*.h5)
truncate -s 2000 "$engine"
expect_refusal "$out/resume.log" "cannot open checkpoint $engine" "$compare" "$@" --output "$out/stopped" --resume
echo "truncated HDF5 inputs: refused with our message only"
exit 0
