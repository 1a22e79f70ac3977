#!/usr/bin/env bash
# lfo_continuum.sh OUTDIR -- COMMAND...: runs `lfo --continuum` with --output OUTDIR, expects exit 0,
# the continuum and the "particles vs continuum" lines, lfo-continuum.h5 beside lfo.h5, and both
# spectra and both z_cm series in the plots' data and scripts.
set -u
out=$1; shift
[ "$1" = "--" ] && shift
rm -rf "$out"
log=$("$@" --output "$out" 2>&1); rc=$?
echo "$log" | tail -n 20
fail() { echo "FAIL: $*"; exit 1; }
[ "$rc" -eq 0 ] || fail "exit code $rc"
num='[-+0-9.e]+'
echo "$log" | grep -Eq "continuum \(kinetic, 20 cells, biparabolic floor, rtol $num\): w0 = $num \(w0/wf = $num.*I0 = $num, A0 = $num" ||
  fail "no continuum line"
echo "$log" | grep -Eq "particles vs continuum: w0 $num vs $num, I0 $num vs $num, A0 $num vs $num" ||
  fail "no comparison line"
dir=$out/column-lfo
for f in lfo.h5 lfo-continuum.h5 spectrum.png zcm.png plot-data/spectrum-continuum.dat; do
  [ -s "$dir/$f" ] || fail "missing $dir/$f"
done
listing=$(h5ls -r "$dir/lfo-continuum.h5") || fail "h5ls cannot read lfo-continuum.h5"
for d in /spectrum/omega /spectrum/psd /zcm/run_0 /provenance; do
  echo "$listing" | grep -q "^$d " || fail "lfo-continuum.h5 lacks $d"
done
grep -q "spectrum-continuum.dat" "$dir/plot-data/spectrum-png.gp" || fail "the spectrum plot has no continuum line"
grep -q "title 'continuum'" "$dir/plot-data/zcm-png.gp" || fail "the z_cm plot has no continuum line"
head -1 "$dir/plot-data/zcm.dat" | grep -q "z_cm(continuum)" || fail "zcm.dat has no continuum column"
echo "ok"
