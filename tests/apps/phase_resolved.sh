#!/usr/bin/env bash
# phase_resolved.sh OUTDIR -- COMMAND...: a short phase-resolved `compare --case column-vibrated`
# (4 phase bins, T / 16 at the midpoints) into OUTDIR: exit 0, the "phase-resolved" lines on the
# terminal with a periodic continuum, the section in report.md, and in report.json 4 bins with the
# relative L2 deviations of packing fraction, temperature and nT and the continuum's convergence; a
# run without bins of the same case has no such section.
set -u
out=$1; shift
[ "$1" = "--" ] && shift
rm -rf "$out"
short=(--set run.equilibration=20 --set run.duration=100 --set continuum.cells=40)
bins=(--set coarsegrain.phase_bins=4 --set run.sample_interval=0.01308996938995747 --set run.sample_phase=0.03125)
fail() { echo "FAIL: $*"; exit 1; }
log=$("$@" --case column-vibrated "${short[@]}" "${bins[@]}" --output "$out/bins" 2>&1); rc=$?
echo "$log" | tail -n 12
[ "$rc" -eq 0 ] || fail "exit code $rc"
echo "$log" | grep -Eq "phase-resolved, closure kinetic \(4 bins\): continuum periodic after [0-9]+ periods" ||
  fail "no phase-resolved line with a periodic continuum"
dir=$out/bins/column-vibrated
grep -q "^## Phase-resolved comparison" "$dir/report.md" || fail "report.md has no phase-resolved section"
/usr/bin/python3 - "$dir/report.json" <<'PY' || fail "report.json: phase_resolved incomplete"
import json, sys
r = json.load(open(sys.argv[1]))
p = r["phase_resolved"]
assert p["bins"] == 4 and len(p["sample_phases"]) == 16, p["bins"]
c = p["closures"][0]
k = c["continuum"]
assert c["closure"] == "kinetic" and k["converged"] and k["block_change"][-1] < k["tolerance"], k
assert k["cells"] == 40 and k["resolved_floor"], k
assert len(c["bins"]) == 4
for b in c["bins"]:
    assert b["samples"] > 0, b["bin"]
    for f in ("packing_fraction", "temperature", "nT"):
        d = b["deviations"][f]["dense"]
        assert d["cells"] > 0 and d["relative_l2"] is not None and d["rms_sigma"] is not None, (b["bin"], f, d)
PY
log=$("$@" --case column-vibrated "${short[@]}" --output "$out/plain" 2>&1) || fail "the run without bins failed"
echo "$log" | grep -q "^phase-resolved, closure" && fail "a run without bins prints a phase-resolved section"
grep -q "phase_resolved" "$out/plain/column-vibrated/report.json" && fail "report.json of a run without bins has one"
grep -q "Phase-resolved" "$out/plain/column-vibrated/report.md" && fail "report.md of a run without bins has one"
echo "ok"
