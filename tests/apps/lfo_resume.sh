#!/usr/bin/env bash
# lfo_resume.sh OUTDIR -- COMMAND...: an LFO ensemble of two runs stopped once in each run (--stop-at,
# which checkpoints exactly as Ctrl-C does) and resumed gives bitwise the same series and spectrum as
# an uninterrupted ensemble; another resolved ensemble (another seed) is refused; the checkpoint is gone
# after success. COMMAND runs the column-lfo case with --runs 2; --stop-at 15 lies inside each run.
set -u
out=$1; shift
[ "$1" = "--" ] && shift
rm -rf "$out"
mkdir -p "$out"
. "$(dirname "$0")/resume_lib.sh"
run 0 "$out/whole.log" "$@" --output "$out/whole"
whole=$out/whole/column-lfo/lfo.h5
[ -f "$whole" ] || fail "no $whole"
parts=$out/parts/column-lfo

run 1 "$out/stop1.log" "$@" --output "$out/parts" --stop-at 15
grep -q "interrupted" "$out/stop1.log" || fail "no 'interrupted' message"
grep -q -- "--resume" "$out/stop1.log" || fail "the message does not say how to resume"
grep -q '"stage": "run 0"' "$parts/checkpoint/manifest.json" || fail "not a checkpoint of run 0"
[ -e "$parts/lfo.h5" ] && fail "lfo.h5 written by an interrupted ensemble"

run 2 "$out/other.log" "$@" --output "$out/parts" --resume --set run.seed=99
grep -q "different case" "$out/other.log" || fail "no 'different case' message"
grep -q "seed = 99" "$out/other.log" || fail "the message does not name the difference"
[ -f "$parts/checkpoint/manifest.json" ] || fail "the refused checkpoint was deleted"

run 1 "$out/stop2.log" "$@" --output "$out/parts" --resume --stop-at 15
grep -q "resuming run 0" "$out/stop2.log" || fail "did not resume run 0"
grep -q '"stage": "run 1"' "$parts/checkpoint/manifest.json" || fail "not a checkpoint of run 1"
ls "$parts/checkpoint" | grep -q '^ensemble-' || fail "no ensemble state in the checkpoint"

run 0 "$out/final.log" "$@" --output "$out/parts" --resume
grep -q "resuming run 1" "$out/final.log" || fail "did not resume run 1"
[ -e "$parts/checkpoint" ] && fail "checkpoint left behind after success"
same_series "$whole" "$parts/lfo.h5" "the uninterrupted ensemble"
echo "lfo resume: identical series and spectrum after two interruptions"
exit 0
