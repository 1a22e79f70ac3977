#!/usr/bin/env bash
# disk_full_trajectory.sh SIMULATE OUTDIR: a trajectory whose writes fail part-way (the file-size
# limit stands in for a full disk, as in disk_full.sh) stops the run with exit 1 and a message naming
# the trajectory and the system's reason; no partial trajectory and no temporary file is left, and
# the process does not crash at exit (a file whose HDF5 write failed stays open inside the library).
set -u
exe=$1 out=$2
rm -rf "$out"
msg=$( (trap '' XFSZ; ulimit -f 200; exec "$exe" --output "$out" --set run.equilibration=10 --set run.duration=2000 \
  --set run.trajectory_interval=1) 2>&1)
rc=$?
echo "$msg" | tail -n 2
[ "$rc" -eq 1 ] || { echo "FAIL: exit code $rc, expected 1"; exit 1; }
echo "$msg" | grep -q "H5MD write of .* failed (file write failed: File too large) writing $out/leidenfrost/trajectory.h5; the trajectory is not kept" ||
  { echo "FAIL: message"; exit 1; }
[ -e "$out/leidenfrost/trajectory.h5" ] && { echo "FAIL: a partial trajectory was kept"; exit 1; }
if ls -a "$out/leidenfrost" | grep -q '\.tmp\.'; then echo "FAIL: temporary files left"; exit 1; fi
echo "ok"
exit 0
