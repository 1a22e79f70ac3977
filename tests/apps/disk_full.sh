#!/usr/bin/env bash
# disk_full.sh COMPARE OUTDIR: a compare run whose writes fail part-way (the file-size limit
# stands in for a full disk: the same failed write(2), EFBIG instead of ENOSPC, no privileges
# needed) exits 1 with a message naming the file and the system's reason, leaves every file of
# the earlier result as it was (a new continuum file beside an old particle file would be a
# mixed result) and no temporary file behind, and does not crash (HDF5 used to segfault at exit
# after a failed flush).
set -u
exe=$1 out=$2
short=(--set run.equilibration=200 --set run.duration=2000)
rm -rf "$out"
"$exe" --output "$out" "${short[@]}" >/dev/null 2>&1 || { echo "FAIL: the first run failed"; exit 1; }
# .lock records each run (pid, start time): it is not part of the result.
sums() { (cd "$out/leidenfrost" && find . -maxdepth 1 -type f ! -name .lock | sort | xargs sha256sum); }
before=$(sums)
# 64 KiB: the continuum file (25 KB) fits, the particle file (about 120 KB) does not.
msg=$( (trap '' XFSZ; ulimit -f 64; exec "$exe" --output "$out" "${short[@]}") 2>&1)
rc=$?
echo "$msg" | tail -n 3
[ "$rc" -eq 1 ] || { echo "FAIL: exit code $rc, expected 1"; exit 1; }
echo "$msg" | grep -Eq "cannot write '[^']*particles.h5': write failed: File too large" || { echo "FAIL: message"; exit 1; }
[ "$(sums)" = "$before" ] || { echo "FAIL: the earlier result changed"; exit 1; }
if ls -a "$out/leidenfrost" | grep -q '\.tmp\.'; then echo "FAIL: temporary files left"; exit 1; fi
exit 0
