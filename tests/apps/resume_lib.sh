# resume_lib.sh: the helpers of the stop-and-resume scripts (sourced).
fail() { echo "FAIL: $*"; exit 1; }
run() {  # run EXPECTED_CODE LOG ARGS...: runs ARGS with its output in LOG, shows its tail, checks the exit code
  local code=$1 log=$2
  shift 2
  "$@" >"$log" 2>&1
  local rc=$?
  tail -n 4 "$log"
  [ "$rc" -eq "$code" ] || fail "exit code $rc, expected $code: $*"
}
same_series() {  # same_series WHOLE RESUMED WHAT: /zcm and /spectrum of two lfo result files are identical
  local d log
  log=$(dirname "$2")/h5diff.log
  for d in /zcm /spectrum; do
    h5diff -r "$1" "$2" $d $d >"$log" 2>&1 ||
      { grep -v "0 differences" "$log" | head -20; fail "resumed $d differs from $3"; }
  done
}
