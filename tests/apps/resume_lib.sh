# resume_lib.sh: the helpers of the lfo stop-and-resume scripts (sourced).
fail() { echo "FAIL: $*"; exit 1; }
run() {  # run EXPECTED_CODE LOG ARGS...: runs ARGS with its output in LOG, shows its tail, checks the exit code
  local code=$1 log=$2
  shift 2
  "$@" >"$log" 2>&1
  local rc=$?
  tail -n 4 "$log"
  [ "$rc" -eq "$code" ] || fail "exit code $rc, expected $code: $*"
}
