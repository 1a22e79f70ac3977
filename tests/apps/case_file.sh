#!/usr/bin/env bash
# case_file.sh OUTDIR REPO -- COMPARE SIMULATE SOLVE SCALING ARGS...: `--case FILE` (relative or absolute)
# writes into <output>/<case name>/ exactly like `--case NAME`, in every program, and the resolved case
# carried by report.json, saved to a file and rerun with --case, writes there too and reproduces the
# fields bit for bit.
set -u
out=$1 repo=$2
shift 3
compare=$1 simulate=$2 solve=$3 scaling=$4
shift 4
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
run() {  # run LOG COMMAND...: must exit 0
  local log=$1
  shift
  "$@" >"$log" 2>&1
  local rc=$?
  [ "$rc" -eq 0 ] || { cat "$log"; fail "exit code $rc: $*"; }
}
(cd "$repo" && run "$out/rel.log" "$compare" --case data/cases/leidenfrost.toml "$@" --output "$out/rel") || exit 1
[ -f "$out/rel/leidenfrost/report.json" ] || fail "relative --case: no $out/rel/leidenfrost/report.json"
[ "$(ls "$out/rel")" = "leidenfrost" ] || fail "relative --case: output holds $(ls "$out/rel")"
run "$out/abs.log" "$compare" --case "$repo/data/cases/leidenfrost.toml" "$@" --output "$out/abs"
[ -f "$out/abs/leidenfrost/report.json" ] || fail "absolute --case: no $out/abs/leidenfrost/report.json"
run "$out/sim.log" "$simulate" --case "$repo/data/cases/leidenfrost.toml" "$@" --output "$out/sim"
[ -f "$out/sim/leidenfrost/particles.h5" ] || fail "simulate --case FILE: no $out/sim/leidenfrost/particles.h5"
run "$out/solve.log" "$solve" --case "$repo/data/cases/leidenfrost.toml" --output "$out/solve"
[ -f "$out/solve/leidenfrost/continuum-rivas2015.h5" ] || fail "solve --case FILE: no $out/solve/leidenfrost/"
run "$out/scaling.log" "$scaling" --case "$repo/data/cases/column-quasielastic.toml" --d 1,1/2 --dry-run \
  --output "$out/scaling"
[ -d "$out/scaling/column-quasielastic-scaling/cases" ] || fail "scaling --case FILE: no study named after the case"

# The resolved case is one JSON string: undo its \n and \" escapes.
sed -n 's/^ *"case_toml": "\(.*\)",\{0,1\}$/\1/p' "$out/abs/leidenfrost/report.json" |
  sed -e 's/\\n/\n/g' -e 's/\\"/"/g' >"$out/resolved.toml"
grep -q '^name = "leidenfrost"$' "$out/resolved.toml" || fail "no resolved case in report.json"
run "$out/again.log" "$compare" --case "$out/resolved.toml" --output "$out/again"
[ -f "$out/again/leidenfrost/particles.h5" ] || fail "resolved case: no $out/again/leidenfrost/particles.h5"
h5diff "$out/abs/leidenfrost/particles.h5" "$out/again/leidenfrost/particles.h5" /fields /fields >/dev/null ||
  fail "the resolved case does not reproduce the fields"
echo "case files: output by case name, resolved case reproduces the run"
exit 0
