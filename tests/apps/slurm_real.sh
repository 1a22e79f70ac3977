#!/usr/bin/env bash
# slurm_real.sh OUTDIR SLURM_LOCAL COMPARE -- ARGS... : `compare --runs 2 --emit-slurm DIR`, the
# emitted array submitted to a real Slurm with `sbatch --wait`, and `compare --collect DIR` give
# the particles.h5 of `compare --runs 2 --jobs 1` (h5diff, provenance excluded).
# The cluster: the one sinfo already answers for (a developer's Slurm, or SLURM_CONF), else a
# one-node cluster started here with SLURM_LOCAL (scripts/slurm-local.sh) in a private directory
# and stopped again on exit. The output directory must be visible to the node that runs the
# tasks: this host, or a shared file system.
set -u
out=$1 slurm_local=$2 program=$3
shift 4
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
run() {  # run EXPECTED_CODE LOG COMMAND...
  local code=$1 log=$2
  shift 2
  "$@" >"$log" 2>&1
  local rc=$?
  [ "$rc" -eq "$code" ] || { tail -n 20 "$log"; fail "exit code $rc, expected $code: $*"; }
}

cluster=""
job=""
cleanup() {
  [ -n "$job" ] && timeout 10 scancel "$job" 2>/dev/null
  if [ -n "$cluster" ]; then
    GW_SLURM_DIR=$cluster timeout 60 "$slurm_local" stop >/dev/null
    rm -rf "$cluster"
  fi
}
trap cleanup EXIT
if timeout 15 sinfo -h -o %a >/dev/null 2>&1; then
  echo "using the running Slurm cluster (${SLURM_CONF:-default slurm.conf})"
else
  # Short and private: the munge socket's path must fit a Unix socket address.
  cluster=$(mktemp -d /tmp/gw-slurm.XXXXXX) || fail "mktemp"
  GW_SLURM_DIR=$cluster timeout 90 "$slurm_local" start >"$out/cluster.log" 2>&1 \
    || { cat "$out/cluster.log"; fail "could not start a one-node Slurm cluster"; }
  export SLURM_CONF=$cluster/slurm.conf
  echo "started a one-node Slurm cluster in $cluster"
fi

field=leidenfrost/particles.h5
run 0 "$out/serial.log" "$program" "$@" --runs 2 --jobs 1 --output "$out/serial"
run 0 "$out/emit.log" "$program" "$@" --runs 2 --emit-slurm "$out/slurm" --output "$out/batch"
# --wait: sbatch returns when every array task has ended, with a non-zero code if one failed.
timeout 300 sbatch --parsable --wait "$out/slurm/submit.sbatch" >"$out/sbatch.out" 2>"$out/sbatch.err"
rc=$?
job=$(head -n 1 "$out/sbatch.out" | cut -d';' -f1)
[ "$rc" -eq 124 ] && { squeue 2>&1 | tail -n 5; fail "the array job $job did not end within 300 s"; }
[ "$rc" -eq 0 ] || { cat "$out/sbatch.err"; tail -n 5 "$out"/batch/leidenfrost/runs/*/log.txt; fail "sbatch --wait: exit code $rc"; }
job_done=$job
job=""
[[ $job_done =~ ^[0-9]+$ ]] || fail "sbatch printed no job id: '$(cat "$out/sbatch.out")'"
for k in 0 1; do
  [ -f "$out/slurm/slurm-${job_done}_$k.out" ] || fail "array task $k of job $job_done left no slurm-${job_done}_$k.out"
done
for s in seed-1 seed-2; do
  [ -f "$out/batch/leidenfrost/runs/$s/done" ] || fail "$s has no done marker after the array job"
done
run 0 "$out/collect.log" "$program" --collect "$out/slurm"
[ -f "$out/batch/$field" ] || fail "--collect wrote no $field"
h5diff --exclude-path /provenance "$out/serial/$field" "$out/batch/$field" >/dev/null \
  || { h5diff -r --exclude-path /provenance "$out/serial/$field" "$out/batch/$field" | tail -n 20
       fail "the ensemble collected from the Slurm array job differs from the local one"; }
echo "OK (array job $job_done)"
