#!/usr/bin/env bash
# simulate_files.sh OUTDIR -- SIMULATE ARGS...: `simulate` writes particles.h5 (with provenance),
# timeseries.csv and an H5MD trajectory, prints a one-line summary; a second case started from the
# trajectory's last frame ([initial] type = "file") begins exactly in that state.
set -u
out=$1
shift 2
sim=$1
shift
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
"$sim" "$@" --set run.trajectory_interval=10 --output "$out/first" >"$out/first.log" 2>&1 || { cat "$out/first.log"; fail "simulate failed"; }
cat "$out/first.log"
dir=$out/first/leidenfrost
grep -Eq "^leidenfrost: [0-9]+ events \([0-9.e+]+ events/s\), [0-9]+ pair \+ [0-9]+ wall collisions, [0-9]+ numerical repairs, wall time" "$out/first.log" || fail "no summary line"
for f in particles.h5 timeseries.csv trajectory.h5 run.json; do [ -s "$dir/$f" ] || fail "no $f"; done
[ -e "$dir/checkpoint" ] && fail "checkpoint left behind"
h5dump -A -g /provenance "$dir/particles.h5" >"$out/prov.txt" || fail "no /provenance in particles.h5"
grep -A10 '"program"' "$out/prov.txt" | grep -q '"simulate"' || fail "provenance program is not simulate"
grep -A10 '"case_toml"' "$out/prov.txt" | grep -q 'Resolved case' || fail "no resolved case in the provenance"
grep -q '"program": "simulate"' "$dir/run.json" || fail "run.json lacks the provenance"
grep -q '"case_toml": "# Resolved case' "$dir/run.json" || fail "run.json lacks the resolved case"
grep -q '"trajectory.h5"' "$dir/run.json" || fail "run.json does not list the trajectory"
h5dump -A -g /parameters "$dir/trajectory.h5" | grep -q 'Resolved case' || fail "no case in the trajectory"
grep -q "sound_speed" <(h5ls "$dir/particles.h5/fields") || fail "no sound speed field"
# 100 + 900 time units, frames every 10 (every 20th sample): 101 frames (t = 0, 10, ..., 1000)
frames=$(h5ls "$dir/trajectory.h5/particles/all/position" | awk '/^time/ {print $3}' | tr -d '{}' | cut -d/ -f1)
[ "$frames" = "101" ] || fail "trajectory has $frames frames, expected 101"
rows=$(($(grep -cv '^#' "$dir/timeseries.csv") - 1))
[ "$rows" = "2001" ] || fail "timeseries.csv has $rows rows, expected 2001"

traj=$(cd "$dir" && pwd)/trajectory.h5
"$sim" "$@" --set initial.type=file --set "initial.file=\"$traj\"" --set run.trajectory_interval=10 \
  --output "$out/second" >"$out/second.log" 2>&1 || { cat "$out/second.log"; fail "start from file failed"; }
last() { h5dump -d "/particles/all/$2/value" -s "$3,0,0" -c "1,60,2" "$1" | sed -n '/DATA {/,/}/p' | sed 's/^ *([0-9,]*)://'; }
for q in position velocity; do
  diff <(last "$traj" $q 100) <(last "$out/second/leidenfrost/trajectory.h5" $q 0) >/dev/null ||
    fail "the second run does not start from the last frame ($q)"
done
# ... and a different starting state gives a different run (the check above can fail).
diff <(last "$traj" position 0) <(last "$out/second/leidenfrost/trajectory.h5" position 0) >/dev/null &&
  fail "first frames of the two runs are identical"
echo "simulate: files, provenance and start from file ok"
exit 0
