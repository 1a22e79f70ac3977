#!/usr/bin/env bash
# lfo.sh OUTDIR -- COMMAND...: runs the lfo program with --output OUTDIR, expects exit 0, the figures
# on stdout, and lfo.h5 (spectrum, one z_cm series per run, provenance) plus both plots as PNG and SVG.
set -u
out=$1; shift
[ "$1" = "--" ] && shift
rm -rf "$out"
log=$("$@" --output "$out" 2>&1); rc=$?
echo "$log" | tail -n 20
fail() { echo "FAIL: $*"; exit 1; }
[ "$rc" -eq 0 ] || fail "exit code $rc"
num='[-+0-9.e]+'
echo "$log" | grep -Eq "w0 = $num \(drive 12,.*I0 = $num, A0 = $num \+- $num" || fail "no w0, I0, A0 line"
echo "$log" | grep -Eq "\(2\.23\) sqrt\(g rho_g / m_s\) = $num, \(2\.25\) sqrt\(gamma g / h_g\) = $num" ||
  fail "no model frequencies"
echo "$log" | grep -Eq "^column-lfo: 2 run\(s\)" || fail "not 2 runs"
dir=$out/column-lfo
for f in lfo.h5 spectrum.png spectrum.svg zcm.png zcm.svg; do [ -s "$dir/$f" ] || fail "missing $dir/$f"; done
ls "$dir" | grep -q '\.tmp' && fail "temporary file left in $dir"
listing=$(h5ls -r "$dir/lfo.h5") || fail "h5ls cannot read lfo.h5"
for d in /spectrum/omega /spectrum/psd /spectrum/psd_error /zcm/run_0 /zcm/run_1 /provenance; do
  echo "$listing" | grep -q "^$d " || fail "lfo.h5 lacks $d"
done
h5dump -a /provenance/case_toml "$dir/lfo.h5" | grep -q 'type = "vibration"' ||
  fail "lfo.h5 provenance lacks the resolved case"
h5dump -a /provenance/program "$dir/lfo.h5" | grep -q '"lfo"' || fail "lfo.h5 provenance lacks program lfo"
grep -q "set ylabel 'psd of z_cm \[d^2 (d/g)^1/2 / rad\]'" "$dir/plot-data/spectrum-png.gp" ||
  fail "the spectrum's y axis has no units"
file "$dir/spectrum.png" | grep -q PNG || fail "spectrum.png is not a PNG"
grep -q '<svg' "$dir/spectrum.svg" || fail "spectrum.svg is not an SVG"
echo "ok"
