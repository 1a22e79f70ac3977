#!/usr/bin/env bash
# lfo_continuum_resume.sh OUTDIR -- COMMAND...: `lfo --continuum` stopped in its continuum part
# (--stop-at, which checkpoints exactly as Ctrl-C does, in <case>/checkpoint-continuum) and resumed
# gives bitwise the same continuum series and spectrum as an uninterrupted run (the bi-parabolic
# drive: the checkpoint is taken on a kink of the floor's velocity, where the run restarts CVODE
# anyway); a resume with other continuum settings is refused and keeps the checkpoint; no
# checkpoint is left after success. COMMAND runs column-lfo with --continuum; --stop-at 15 lies
# inside the run.
set -u
out=$1; shift
[ "$1" = "--" ] && shift
rm -rf "$out"
mkdir -p "$out"
. "$(dirname "$0")/resume_lib.sh"
run 0 "$out/whole.log" "$@" --output "$out/whole"
whole=$out/whole/column-lfo/lfo-continuum.h5
[ -f "$whole" ] || fail "no $whole"
parts=$out/parts/column-lfo
cp=$parts/checkpoint-continuum

# The particle run stops first; resumed with the same --stop-at it finishes, then the continuum stops.
run 1 "$out/stop1.log" "$@" --output "$out/parts" --stop-at 15
run 1 "$out/stop2.log" "$@" --output "$out/parts" --resume --stop-at 15
grep -q "continuum: interrupted at t = " "$out/stop2.log" || fail "the continuum was not interrupted"
grep -q -- "--resume" "$out/stop2.log" || fail "the message does not say how to resume"
[ -f "$cp/manifest.json" ] || fail "no continuum checkpoint"
ls "$cp" | grep -q '^dynamic-' || fail "no continuum state in the checkpoint"
[ -e "$parts/lfo-continuum.h5" ] && fail "lfo-continuum.h5 written by an interrupted run"

run 2 "$out/other.log" "$@" --output "$out/parts" --resume --continuum-rtol 2e-6
grep -q "different case" "$out/other.log" || fail "no 'different case' message"
grep -q "rtol" "$out/other.log" || fail "the message does not name the difference"
[ -f "$cp/manifest.json" ] || fail "the refused checkpoint was deleted"

run 0 "$out/final.log" "$@" --output "$out/parts" --resume
grep -q "continuum: resuming at t = " "$out/final.log" || fail "the continuum did not resume"
[ -e "$cp" ] && fail "continuum checkpoint left behind after success"
same_series "$whole" "$parts/lfo-continuum.h5" "the uninterrupted run"
echo "lfo continuum resume: identical series and spectrum after an interruption"
exit 0
