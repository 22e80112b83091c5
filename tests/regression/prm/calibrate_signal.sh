#!/bin/bash
# SIGTERM, the output directory's lock and --resume on `cohflow calibrate`:
#   1. the tiny campaign, paused (SIGSTOP) once a running cell has written a
#      checkpoint, so that it holds its lock whatever the machine's speed: a
#      second campaign in the same directory (serial and, with MPIEXEC, on
#      2 ranks) is refused with exit 2, naming the holder, and touches
#      nothing;
#   2. SIGTERM: no more cells are handed out, the running ones stop at
#      their next record boundary with a checkpoint, none is recorded as
#      failed, the campaign exits 143 saying how to continue;
#   3. that command continues the half-run cells and gives the
#      uninterrupted table;
#   4. --resume on the finished campaign does nothing (exit 0, no file
#      rewritten).
# Usage: calibrate_signal.sh COHFLOW PRM OUT NUMDIFF EXPECTED_CSV [MPIEXEC]
set -u
cohflow=$1 prm=$2 out=$3 numdiff=$4 expected=$5 mpiexec=${6:-}
fail() { echo "calibrate_signal: $*"; exit 1; }
pid=
# A paused run left behind by a failed check would hold the test's output
# open (and its directory locked) for ever.
end_paused_run() { [ -n "$pid" ] && kill -9 $pid 2>/dev/null; }
trap end_paused_run EXIT
source "$(dirname "$0")/signal_checks.sh"

rm -rf "$out" "$out.err"
"$cohflow" calibrate "$prm" --output "$out" --quiet --jobs 2 2>"$out.err" &
pid=$!
for _ in $(seq 1 6000); do # at most 300 s
  compgen -G "$out/cells/*.checkpoint" >/dev/null && break
  kill -0 $pid 2>/dev/null || fail "the campaign ended before any checkpoint"
  sleep 0.05
done
kill -STOP $pid
[ -e "$out/table.csv" ] && fail "the campaign finished before the pause"

expect_second_writer_refused calibrate "$out"

kill -TERM $pid
kill -CONT $pid
wait $pid
rc=$?
err=$(cat "$out.err")
[ $rc -eq 143 ] || fail "SIGTERM: exit $rc instead of 143: $err"
grep -q "interrupted: .* running cells stopped at a record boundary with a checkpoint in .*; continue with: cohflow calibrate $prm --output $out --resume" <<<"$err" ||
  fail "SIGTERM: no message saying how to continue: $err"
[ -e "$out/.cohflow.lock" ] && fail "SIGTERM: the lock was left behind"
[ -e "$out/table.csv" ] && fail "SIGTERM: the campaign went on to its end"
compgen -G "$out/cells/*.checkpoint" >/dev/null ||
  fail "SIGTERM: no checkpoint of the stopped cells"
info=$("$cohflow" table info "$out/table.h5" 2>&1) || fail "table info: $info"
grep -q "failed" <<<"$info" && fail "SIGTERM: a stopped cell was recorded as failed: $info"

resume=$(printed_resume_command "$err")
# shellcheck disable=SC2086 # the printed command's words
log=$("$cohflow" $resume --jobs 2 2>&1) || fail "the printed resume command failed: $log"
grep -q "half-run cells\? continues\? from" <<<"$log" ||
  fail "the resumed campaign did not continue the stopped cells: $log"
"$numdiff" -q -a 1e-9 -r 1e-7 -s ', \t\n' "$expected" "$out/table.csv" ||
  fail "the table resumed after SIGTERM differs from the uninterrupted one"

expect_nothing_to_resume calibrate "$out"
echo "calibrate_signal: lock, SIGTERM, resume and a finished campaign as documented"
