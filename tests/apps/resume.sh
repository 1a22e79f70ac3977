#!/usr/bin/env bash
# resume.sh OUTDIR PROGRAM -- COMMAND... : a run stopped twice (once during equilibration, once during
# averaging, via --stop-at, which checkpoints exactly as Ctrl-C does) and resumed gives bitwise the same
# particles.h5 field values as an uninterrupted run; resuming with another resolved case is refused;
# the checkpoint is gone after success. PROGRAM is "compare" or "simulate" (which files to expect).
# --stop-at times are in case time units (the caller's case: equilibration 100, duration 900).
set -u
out=$1 program=$2
shift 3
rm -rf "$out"
mkdir -p "$out"
. "$(dirname "$0")/resume_lib.sh"
case_dir=leidenfrost
run 0 "$out/whole.log" "$@" --output "$out/whole"
fields=$out/whole/$case_dir/particles.h5
[ -f "$fields" ] || fail "no $fields"

run 1 "$out/stop1.log" "$@" --output "$out/parts" --stop-at 40
grep -q "interrupted" "$out/stop1.log" || fail "no 'interrupted' message"
grep -q -- "--resume" "$out/stop1.log" || fail "the message does not say how to resume"
[ -f "$out/parts/$case_dir/checkpoint/manifest.json" ] || fail "no checkpoint after the stop"
[ -e "$out/parts/$case_dir/particles.h5" ] && fail "particles.h5 written by an interrupted run"
grep -q '"stage": "equilibration"' "$out/parts/$case_dir/checkpoint/manifest.json" || fail "not an equilibration checkpoint"

# Another resolved case (longer averaging) must not continue this checkpoint.
run 2 "$out/other.log" "$@" --output "$out/parts" --resume --set run.duration=1000
grep -q "different case" "$out/other.log" || fail "no 'different case' message"
grep -q "run.duration\|duration = " "$out/other.log" || fail "the message does not name the difference"

run 1 "$out/stop2.log" "$@" --output "$out/parts" --resume --stop-at 500
grep -q "resuming equilibration" "$out/stop2.log" || fail "did not resume equilibration"
grep -q '"stage": "averaging"' "$out/parts/$case_dir/checkpoint/manifest.json" || fail "not an averaging checkpoint"
ls "$out/parts/$case_dir/checkpoint" | grep -q '^cg-' || fail "no coarse-grainer state in the checkpoint"

run 0 "$out/final.log" "$@" --output "$out/parts" --resume
grep -q "resuming averaging" "$out/final.log" || fail "did not resume averaging"
[ -e "$out/parts/$case_dir/checkpoint" ] && fail "checkpoint left behind after success"
h5diff -r "$fields" "$out/parts/$case_dir/particles.h5" /fields /fields >"$out/h5diff.log" 2>&1 ||
  { grep -v "0 differences" "$out/h5diff.log" | head -20; fail "resumed fields differ from the uninterrupted run"; }
# Periodic checkpoints (here after every chunk of the run) change nothing either.
run 1 "$out/periodic1.log" "$@" --set run.checkpoint_interval=1e-9 --output "$out/periodic" --stop-at 500
gen=$(grep '"generation"' "$out/periodic/$case_dir/checkpoint/manifest.json" | tr -dc 0-9)
[ "$gen" -ge 3 ] || fail "expected several periodic checkpoints before t = 500, generation $gen"
[ "$(ls "$out/periodic/$case_dir/checkpoint" | grep -c '^engine-')" = 1 ] || fail "old checkpoint generations left"
run 0 "$out/periodic2.log" "$@" --set run.checkpoint_interval=1e-9 --output "$out/periodic" --resume
h5diff -r "$fields" "$out/periodic/$case_dir/particles.h5" /fields /fields >/dev/null 2>&1 ||
  fail "fields with periodic checkpoints differ from the uninterrupted run"
# The comparison can see a difference: another seed gives other fields.
run 0 "$out/seed.log" "$@" --output "$out/seed" --seed 2
h5diff "$fields" "$out/seed/$case_dir/particles.h5" /fields /fields >/dev/null 2>&1 && fail "h5diff sees no difference between seeds"
if [ "$program" = "compare" ]; then
  [ -f "$out/parts/$case_dir/report.json" ] || fail "no report.json after the resumed run"
else
  [ -f "$out/parts/$case_dir/timeseries.csv" ] || fail "no timeseries.csv after the resumed run"
  cmp -s "$out/whole/$case_dir/timeseries.csv" "$out/parts/$case_dir/timeseries.csv" ||
    fail "resumed time series differs from the uninterrupted one"
fi
echo "resume: identical fields after two interruptions"
exit 0
