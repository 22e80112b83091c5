#!/bin/bash
# SIGTERM, the output directory's lock and --resume on `cohflow shear`:
#   1. the uninterrupted run, in OUT/full;
#   2. a run in OUT/cut, paused (SIGSTOP) once it has written a checkpoint,
#      so that it holds its lock whatever the machine's speed: a second
#      writer is refused with exit 2, naming the directory and the holder's
#      pid and host, and touches nothing (shear is serial: on 2 ranks it is
#      refused before it looks at the directory, regression.shear_two_ranks);
#   3. SIGTERM: the run stops at its next record boundary, exits 143, says
#      how to continue, releases its lock; that command gives the
#      uninterrupted run's summary.json and last snapshot bit for bit;
#   4. --resume on the finished run does nothing (exit 0, no file
#      rewritten); on a missing or empty directory it is refused (exit 2);
#   5. two signals: the second ends the run at once (lock released, the
#      checkpoint on disk still resumes).
# Usage: shear_signal.sh COHFLOW PRM OUT
set -u
cohflow=$1 prm=$2 out=$3 mpiexec=
fail() { echo "shear_signal: $*"; exit 1; }
pid=
# A paused run left behind by a failed check would hold the test's output
# open (and its directory locked) for ever.
end_paused_run() { [ -n "$pid" ] && kill -9 $pid 2>/dev/null; }
trap end_paused_run EXIT
lock=.cohflow.lock
source "$(dirname "$0")/signal_checks.sh"

# Starts a run in $1 in the background (pid in $pid, stderr in $1.err) and
# pauses it once it has written its first checkpoint.
start_and_pause_at_checkpoint() {
  rm -rf "$1" "$1.err"
  "$cohflow" shear "$prm" --output "$1" --quiet 2>"$1.err" &
  pid=$!
  for _ in $(seq 1 6000); do # at most 300 s
    [ -e "$1/checkpoint.bin" ] && break
    kill -0 $pid 2>/dev/null || fail "the run in $1 ended before any checkpoint"
    sleep 0.05
  done
  kill -STOP $pid
  [ -e "$1/summary.json" ] && fail "the run in $1 finished before the pause"
  [ -e "$1/$lock" ] || fail "a running shear holds no lock in $1"
}

rm -rf "$out"
mkdir -p "$out"
"$cohflow" shear "$prm" --output "$out/full" --quiet ||
  fail "the uninterrupted run failed"

cut=$out/cut
start_and_pause_at_checkpoint "$cut"
expect_second_writer_refused shear "$cut"

kill -TERM $pid
kill -CONT $pid
wait $pid
rc=$?
err=$(cat "$cut.err")
[ $rc -eq 143 ] || fail "SIGTERM: exit $rc instead of 143: $err"
grep -q "interrupted at strain [0-9.]*; continue with: cohflow shear $prm --output $cut --resume" <<<"$err" ||
  fail "SIGTERM: no message saying how to continue: $err"
[ -e "$cut/$lock" ] && fail "SIGTERM: the lock was left behind"
[ -e "$cut/checkpoint.bin" ] || fail "SIGTERM: no checkpoint"
resume=$(printed_resume_command "$err")
# shellcheck disable=SC2086 # the printed command's words
"$cohflow" $resume --quiet || fail "the printed resume command failed: $resume"
last=$(cd "$out/full" && ls particles_*.vtu | sort | tail -1)
for f in summary.json "$last"; do
  cmp -s "$out/full/$f" "$cut/$f" ||
    fail "$f resumed after SIGTERM differs from the uninterrupted run's"
done

expect_nothing_to_resume shear "$cut"

said=$("$cohflow" shear "$prm" --output "$out/none" --resume --quiet 2>&1)
rc=$?
[ $rc -eq 2 ] || fail "--resume on a missing directory: exit $rc: $said"
grep -qF "nothing to resume: '$out/none' does not exist; start the run with: cohflow shear $prm --output $out/none" <<<"$said" ||
  fail "--resume on a missing directory: $said"
[ -e "$out/none" ] && fail "--resume on a missing directory created it"
mkdir "$out/empty"
said=$("$cohflow" shear "$prm" --output "$out/empty" --resume --quiet 2>&1)
rc=$?
[ $rc -eq 2 ] && grep -qF "nothing to resume: '$out/empty' is empty" <<<"$said" ||
  fail "--resume on an empty directory (exit $rc): $said"

twice=$out/twice
start_and_pause_at_checkpoint "$twice"
kill -TERM $pid
kill -INT $pid # both pending while paused: delivered one after the other
kill -CONT $pid
wait $pid
rc=$?
err=$(cat "$twice.err")
[ $rc -eq 130 ] || [ $rc -eq 143 ] || fail "two signals: exit $rc: $err"
grep -q "second signal: stopping at once" <<<"$err" ||
  fail "two signals: the run did not stop at once: $err"
grep -q "interrupted at strain" <<<"$err" &&
  fail "two signals: the run went on to its record boundary: $err"
[ -e "$twice/$lock" ] && fail "two signals: the lock was left behind"
"$cohflow" shear "$prm" --output "$twice" --resume --quiet ||
  fail "two signals: the checkpoint on disk does not resume"
cmp -s "$out/full/summary.json" "$twice/summary.json" ||
  fail "two signals: the resumed summary.json differs from the uninterrupted one"
echo "shear_signal: lock, SIGTERM, resume, finished and missing runs as documented"
