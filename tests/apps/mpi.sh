#!/usr/bin/env bash
# mpi.sh MODE OUTDIR MPIEXEC COMPARE|SCALING -- ARGS... : multi-run programs under mpirun give the
# same results bit for bit as the serial run (docs/cluster.md).
#   ensemble: `compare --runs 4` under mpirun -np 3 and with --jobs 2 equals --jobs 1 (particles.h5
#             compared dataset by dataset with h5diff, provenance excluded: it holds the command
#             line and the time); another base seed differs (the comparison can fail).
#   fault:    under mpirun, members stopped by --stop-at are named with their logs and the run
#             fails; the same command again resumes their checkpoints and equals the serial result;
#             a third run skips the finished members.
#   kill:     under mpirun, a member process killed with SIGKILL after its first checkpoint is
#             named (seed-2, the signal, its rank and its log) once the other member has finished,
#             the command fails and writes no particles.h5; the same command again resumes the
#             killed member's checkpoint and equals the serial result. Then the MPI rank running
#             seed-2 is killed instead: mpirun aborts the job, rank 0 names the members that were
#             running with their ranks and logs, no member process outlives the job (each stops
#             at a checkpoint), nothing is written, and a rerun completes with the serial result.
#             ARGS must make a member run a few seconds and checkpoint often.
#   series:   `compare --T0 15,30 --check` under mpirun -np 2: the same exit code, tables and
#             summary as the serial series, and the same particles.h5 of each temperature.
#   lfo:      `lfo --runs 2` under mpirun -np 2 (each run a member process) gives the serial lfo.h5.
#   scaling:  a two-member scaling study under mpirun -np 3: every member's particles.h5 and the report's
#             plot data equal the serial study's.
set -u
mode=$1 out=$2 mpiexec=$3 program=$4
shift 5
rm -rf "$out"
mkdir -p "$out"
fail() { echo "FAIL: $*"; exit 1; }
# Open MPI refuses to run as root without --allow-run-as-root and more ranks than cores without
# --oversubscribe (this host has 2 cores shared with others).
opts=()
if "$mpiexec" --version 2>&1 | grep -Eq "Open ?MPI|OpenRTE"; then
  opts+=(--oversubscribe)
  [ "$(id -u)" -eq 0 ] && opts+=(--allow-run-as-root)
fi
mpi=("$mpiexec" -np 2 "${opts[@]}")
mpi3=("$mpiexec" -np 3 "${opts[@]}")  # rank 0 dispatches to two workers
run() {  # run EXPECTED_CODE LOG COMMAND...
  local code=$1 log=$2
  shift 2
  "$@" >"$log" 2>&1
  local rc=$?
  [ "$rc" -eq "$code" ] || { tail -n 20 "$log"; fail "exit code $rc, expected $code: $*"; }
}
same_fields() {  # same_fields A.h5 B.h5
  [ -f "$1" ] || fail "no $1"
  [ -f "$2" ] || fail "no $2"
  h5diff --exclude-path /provenance "$1" "$2" >/dev/null || { h5diff -r --exclude-path /provenance "$1" "$2" | tail -n 20; fail "$1 and $2 differ"; }
}
field=leidenfrost/particles.h5

case $mode in
ensemble)
  run 0 "$out/serial.log" "$program" "$@" --runs 4 --jobs 1 --output "$out/serial"
  run 0 "$out/mpi.log" "${mpi3[@]}" "$program" "$@" --runs 4 --output "$out/mpi"
  # Which worker takes which member depends on who asks first; rank 0 only dispatches.
  grep -Eq "on rank [12]" "$out/mpi.log" || fail "no member ran on a worker rank"
  same_fields "$out/serial/$field" "$out/mpi/$field"
  run 0 "$out/jobs2.log" "$program" "$@" --runs 4 --jobs 2 --output "$out/jobs2"
  same_fields "$out/serial/$field" "$out/jobs2/$field"
  [ -f "$out/mpi/leidenfrost/report.md" ] || fail "no report.md from rank 0"
  run 0 "$out/other.log" "$program" "$@" --runs 4 --seed 7 --output "$out/other"
  h5diff --exclude-path /provenance "$out/serial/$field" "$out/other/$field" >/dev/null \
    && fail "base seeds 1 and 7 gave the same fields: the comparison cannot tell runs apart"
  ;;
fault)
  run 0 "$out/serial.log" "$program" "$@" --runs 2 --jobs 1 --output "$out/serial"
  run 1 "$out/stop.log" "${mpi[@]}" "$program" "$@" --runs 2 --stop-at 500 --output "$out/mpi"
  for s in seed-1 seed-2; do
    grep -q "$s (exit code 1.*see $out/mpi/leidenfrost/runs/$s/log.txt)" "$out/stop.log" || fail "$s not named with its log"
    grep -q "interrupted" "$out/mpi/leidenfrost/runs/$s/log.txt" || fail "the log of $s does not say why"
    [ -f "$out/mpi/leidenfrost/runs/$s/checkpoint/manifest.json" ] || fail "$s left no checkpoint"
  done
  [ -e "$out/mpi/$field" ] && fail "particles.h5 written although members failed"
  ls "$out"/mpi/leidenfrost/runs/*/particle-state.h5 >/dev/null 2>&1 && fail "a stopped member wrote its state"
  run 0 "$out/resume.log" "${mpi[@]}" "$program" "$@" --runs 2 --output "$out/mpi"
  for s in seed-1 seed-2; do
    grep -q "resuming averaging at t = 500" "$out/mpi/leidenfrost/runs/$s/log.txt" || fail "$s did not resume its checkpoint"
  done
  same_fields "$out/serial/$field" "$out/mpi/$field"
  run 0 "$out/again.log" "${mpi[@]}" "$program" "$@" --runs 2 --output "$out/mpi"
  [ "$(grep -c "already complete, skipped" "$out/again.log")" -eq 2 ] || fail "finished members were not skipped"
  same_fields "$out/serial/$field" "$out/mpi/$field"
  ;;
kill)
  run 0 "$out/serial.log" "$program" "$@" --runs 2 --jobs 2 --output "$out/serial"
  # Every wait is bounded: a hang is the failure this test is for.
  launch=""
  stop_launch() { kill -TERM "$launch" 2>/dev/null; sleep 2; kill -KILL "$launch" 2>/dev/null; }
  trap '[ -n "$launch" ] && stop_launch' EXIT
  start_and_catch() {  # start_and_catch OUTPUT LOG ARGS...: mpirun in the background; pid: seed-2's process
    local o=$1 l=$2
    shift 2
    "${mpi[@]}" "$program" "$@" --runs 2 --output "$o" >"$l" 2>&1 &
    launch=$!
    local m=$o/leidenfrost/runs/seed-2
    for _ in $(seq 600); do
      [ -f "$m/checkpoint/manifest.json" ] && break
      kill -0 "$launch" 2>/dev/null || break
      sleep 0.05
    done
    [ -f "$m/checkpoint/manifest.json" ] || { tail -n 20 "$l"; fail "seed-2 wrote no checkpoint within 30 s"; }
    pid=$(pgrep -f -- "--member-output $m\$")
    [[ $pid =~ ^[0-9]+$ ]] || fail "no single process of seed-2 to kill (pgrep: '$pid'): did it finish already?"
  }
  wait_launch() {  # wait_launch LOG WHAT: the exit code of mpirun, at most 60 s after WHAT was killed
    for _ in $(seq 600); do kill -0 "$launch" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$launch" 2>/dev/null && { tail -n 20 "$1"; fail "mpirun still running 60 s after $2 was killed"; }
    wait "$launch"
    rc=$?
    launch=""
  }

  # The member process.
  member=$out/mpi/leidenfrost/runs/seed-2
  start_and_catch "$out/mpi" "$out/kill.log" "$@"
  kill -KILL "$pid"
  wait_launch "$out/kill.log" "seed-2"
  [ "$rc" -ne 0 ] || fail "exit code 0 although seed-2 was killed"
  grep -q "1 of 2 members failed" "$out/kill.log" || { tail -n 20 "$out/kill.log"; fail "no failure summary"; }
  grep -q "seed-2 (killed by signal 9, rank [01]; see $member/log.txt)" "$out/kill.log" \
    || { tail -n 20 "$out/kill.log"; fail "seed-2 not named with its signal, rank and log"; }
  grep -q "seed-1 (" "$out/kill.log" && fail "seed-1, which finished, is named as failed"
  [ -f "$out/mpi/leidenfrost/runs/seed-1/done" ] || fail "seed-1 did not complete beside the killed member"
  [ -e "$out/mpi/$field" ] && fail "particles.h5 written although a member was killed"
  [ -e "$member/particle-state.h5" ] && fail "the killed member wrote its state"
  [ -e "$member/done" ] && fail "the killed member has a done marker"
  run 0 "$out/resume.log" "${mpi[@]}" "$program" "$@" --runs 2 --output "$out/mpi"
  grep -q "resuming .*at t = " "$member/log.txt" \
    || { tail -n 5 "$member/log.txt"; fail "seed-2 did not resume its checkpoint"; }
  grep -q "seed-1 already complete, skipped" "$out/resume.log" || fail "the finished seed-1 was not skipped"
  same_fields "$out/serial/$field" "$out/mpi/$field"

  # The rank running it (the member's parent): Open MPI aborts the whole job.
  member=$out/rank/leidenfrost/runs/seed-2
  start_and_catch "$out/rank" "$out/rank.log" "$@"
  rank=$(ps -o ppid= -p "$pid" | tr -d ' ')
  tr '\0' ' ' <"/proc/$rank/cmdline" | grep -q -- "--member" && fail "the parent of seed-2's process is not a rank"
  kill -KILL "$rank"
  wait_launch "$out/rank.log" "rank 1"
  [ "$rc" -ne 0 ] || fail "exit code 0 although a rank was killed"
  grep -q "seed-2 (rank 1; see $member/log.txt)" "$out/rank.log" \
    || { tail -n 20 "$out/rank.log"; fail "rank 0 did not name seed-2 with its rank and log"; }
  for _ in $(seq 300); do pgrep -f -- "--member-output $out/rank/" >/dev/null || break; sleep 0.1; done
  pgrep -a -f -- "--member-output $out/rank/" && fail "member processes outlived the aborted job"
  grep -q "interrupted at t = " "$member/log.txt" || { tail -n 5 "$member/log.txt"; fail "seed-2 did not stop at a checkpoint when its rank died"; }
  [ -e "$out/rank/$field" ] && fail "particles.h5 written although a rank was killed"
  run 0 "$out/rank-resume.log" "${mpi[@]}" "$program" "$@" --runs 2 --output "$out/rank"
  grep -q "resuming .*at t = " "$member/log.txt" || fail "seed-2 did not resume after its rank was killed"
  same_fields "$out/serial/$field" "$out/rank/$field"
  trap - EXIT
  ;;
series)
  # stdout (tables, summary) and stderr (logs, check failures) apart: mpirun forwards them separately.
  "$program" "$@" --T0 15,30 --check --output "$out/serial" >"$out/serial.out" 2>"$out/serial.log"
  code=$?
  [ "$code" -eq 0 ] || [ "$code" -eq 3 ] || { tail -n 20 "$out/serial.log"; fail "serial series: exit code $code"; }
  "${mpi[@]}" "$program" "$@" --T0 15,30 --check --output "$out/mpi" >"$out/mpi.out" 2>"$out/mpi.log"
  rc=$?
  [ "$rc" -eq "$code" ] || { tail -n 20 "$out/mpi.log"; fail "exit code $rc under mpirun, $code serial"; }
  grep -q "on rank 1" "$out/mpi.log" || fail "no comparison ran on rank 1"
  for t in 15 30; do
    same_fields "$out/serial/leidenfrost-T0-$t/particles.h5" "$out/mpi/leidenfrost-T0-$t/particles.h5"
  done
  # What the user reads: the tables, verdicts and summary (the directories differ by name only).
  diff <(sed "s|$out/serial|OUT|" "$out/serial.out") <(sed "s|$out/mpi|OUT|" "$out/mpi.out") \
    || fail "the series under mpirun printed other results"
  grep -q "summary:" "$out/mpi.out" || fail "no summary"
  ;;
lfo)
  run 0 "$out/serial.log" "$program" "$@" --runs 2 --output "$out/serial"
  run 0 "$out/mpi.log" "${mpi[@]}" "$program" "$@" --runs 2 --output "$out/mpi"
  grep -q "on rank 1" "$out/mpi.log" || fail "no run went to rank 1"
  same_fields "$out/serial/column-lfo/lfo.h5" "$out/mpi/column-lfo/lfo.h5"
  ;;
scaling)
  run 0 "$out/serial.log" "$program" "$@" --jobs 1 --output "$out/serial"
  run 0 "$out/mpi.log" "${mpi3[@]}" "$program" "$@" --output "$out/mpi"
  grep -Eq "on rank [12]" "$out/mpi.log" || fail "no member ran on a worker rank"
  n=0
  for f in "$out"/serial/*/runs/*/particles.h5; do
    same_fields "$f" "${f/$out\/serial/$out/mpi}"
    n=$((n + 1))
  done
  [ "$n" -ge 2 ] || fail "only $n members"
  for f in "$out"/serial/*/plot-data/*.dat; do
    cmp -s "$f" "${f/$out\/serial/$out/mpi}" || fail "$f differs from the study under mpirun"
  done
  ;;
*) fail "unknown mode $mode" ;;
esac
echo "OK"
