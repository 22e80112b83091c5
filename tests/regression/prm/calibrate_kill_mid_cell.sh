#!/bin/bash
# Kills (SIGKILL, as a session's end does) the tiny campaign while a cell is
# half-run and holds a checkpoint, then --resume: the cell continues from its
# checkpoint (the log says so), no checkpoint is left at the end, and the table
# equals the uninterrupted one. Polls for the checkpoint instead of guessing a
# time, so it does not depend on the machine's speed.
# Usage: calibrate_kill_mid_cell.sh COHFLOW PRM OUT NUMDIFF EXPECTED_CSV
set -u
cohflow=$1 prm=$2 out=$3 numdiff=$4 expected=$5
fail() { echo "calibrate_kill_mid_cell: $*"; exit 1; }

rm -rf "$out"
"$cohflow" calibrate "$prm" --output "$out" --quiet --jobs 1 &
pid=$!
# A cell can finish (and remove its checkpoint) between the poll and the
# kill: pause the campaign when a checkpoint is seen, and kill it only if
# the checkpoint is still there (else let it go on and poll again).
for _ in $(seq 1 6000); do # at most 300 s
  if compgen -G "$out/cells/*.checkpoint" >/dev/null; then
    kill -STOP $pid 2>/dev/null
    compgen -G "$out/cells/*.checkpoint" >/dev/null && break
    kill -CONT $pid 2>/dev/null
  fi
  if ! kill -0 $pid 2>/dev/null; then
    wait $pid
    fail "the campaign ended (exit status $?) before any checkpoint"
  fi
  sleep 0.05
done
kill -9 $pid
wait $pid 2>/dev/null
compgen -G "$out/cells/*.checkpoint" >/dev/null ||
  fail "no cell checkpoint when the campaign was killed"
[ -e "$out/table.csv" ] && fail "the campaign finished before the kill"

# A damaged checkpoint is read, refused with its name, and the cell recorded
# as failed with that reason (the other cells go on): the resume really
# reads the checkpoint rather than rerunning the cell from scratch.
rm -rf "$out.damaged"
cp -r "$out" "$out.damaged"
for f in "$out.damaged"/cells/*.checkpoint; do truncate -s 200 "$f"; done
"$cohflow" calibrate "$prm" --output "$out.damaged" --resume --quiet --jobs 1 \
  >/dev/null 2>&1
info=$("$cohflow" table info "$out.damaged/table.h5" 2>&1)
grep -q "failed: cannot resume from '.*\.checkpoint'" <<<"$info" ||
  fail "a damaged checkpoint was not refused:"$'\n'"$info"

log=$("$cohflow" calibrate "$prm" --output "$out" --resume --jobs 1 2>&1) ||
  fail "the resumed campaign failed:"$'\n'"$log"
grep -q "1 half-run cell continues from its checkpoint" <<<"$log" ||
  fail "the resumed campaign did not continue the half-run cell:"$'\n'"$log"
compgen -G "$out/cells/*.checkpoint" >/dev/null &&
  fail "checkpoints left behind by a finished campaign"
"$numdiff" -q -a 1e-9 -r 1e-7 -s ', \t\n' "$expected" "$out/table.csv" ||
  fail "the table resumed from a half-run cell differs from the uninterrupted one"
echo "calibrate_kill_mid_cell: resumed mid-cell, same table"
