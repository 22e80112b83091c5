#!/bin/bash
# Write failures (a full disk) injected with COHFLOW_FAULT_WRITE=NAME[:N]
# (coupling/output_directory.cc): every run ends, on every rank, with
# exit 1 and the file and the system's reason on stderr, and releases its
# lock; none hangs (each run under `timeout`, 124 is a hang):
#   1. `flow` on 2 ranks, a write of rank 0 alone (the .pvtu record) and of
#      rank 1 alone (its .vtu piece) between two solves' collectives;
#   2. `calibrate` on 2 ranks, the table failing after a few cells;
#   3. `calibrate` with a cell's checkpoint failing (serial and 2 ranks):
#      the cell is not recorded as failed, the message says how to
#      continue, and --resume gives the uninterrupted table (with
#      EXPECTED_CSV);
#   4. `flow` on 2 ranks with an on-the-fly calibration (closed-form micro
#      model), on_the_fly.json failing on rank 0 after the solve;
#   5. on a real full disk (a 60 KiB tmpfs, when this user may mount one):
#      `flow` on 2 ranks and `table fit` (HDF5) end with exit 1 or 2, no
#      hang and no crash.
# Usage: write_faults.sh COHFLOW FLOW_PRM CALIBRATE_PRM OUT NUMDIFF MPIEXEC [EXPECTED_CSV]
set -u
cohflow=$1 flow_prm=$2 calibrate_prm=$3 out=$4 numdiff=$5 mpiexec=$6
expected=${7:-}
fail() { echo "write_faults: $*"; exit 1; }
rm -rf "$out"
mkdir -p "$out"

# expect_stopped DIR FAULT WORDS COMMAND...: exit 1, WORDS on stderr, no lock.
expect_stopped() {
  local dir=$1 fault=$2 words=$3 log rc
  shift 3
  log=$(COHFLOW_FAULT_WRITE=$fault timeout 300 "$@" --output "$dir" --quiet 2>&1)
  rc=$?
  [ $rc -eq 124 ] && fail "hung with a failed write of $fault"
  [ $rc -eq 1 ] || fail "exit $rc instead of 1 with a failed write of $fault: $log"
  grep -q "$words" <<<"$log" || fail "no '$words' on stderr ($fault): $log"
  [ -e "$dir/.cohflow.lock" ] && fail "the lock was left behind ($fault)"
  return 0
}
space="No space left on device (injected by COHFLOW_FAULT_WRITE)"

# 1. flow, 2 ranks
expect_stopped "$out/flow_rank0" solution_00.pvtu \
  "cohflow: error: cannot write '.*solution_00.pvtu': $space" \
  $mpiexec -np 2 "$cohflow" flow "$flow_prm"
expect_stopped "$out/flow_rank1" solution_00.0001.vtu \
  "cohflow: error: cannot write '.*solution_00.0001.vtu': $space" \
  $mpiexec -np 2 "$cohflow" flow "$flow_prm"

# 2. calibrate, 2 ranks: the table's third write (after two cells)
expect_stopped "$out/table" table.h5:3 "cannot write '.*table.h5': $space" \
  $mpiexec -np 2 "$cohflow" calibrate "$calibrate_prm" --jobs 1

# 3. a cell's checkpoint: retried on --resume
checkpoint=cell_i000_eta001_r000.checkpoint
for ranks in 1 2; do
  dir=$out/checkpoint_$ranks
  expect_stopped "$dir" $checkpoint \
    "cohflow calibrate: 1 cell could not run: cannot write '.*$checkpoint': $space; not recorded as failed (3 of 4 cells .*); fix the cause and continue with: cohflow calibrate .* --resume" \
    $mpiexec -np $ranks "$cohflow" calibrate "$calibrate_prm" --jobs 1
  info=$("$cohflow" table info "$dir/table.h5" 2>&1) || fail "table info: $info"
  grep -q "3 run" <<<"$info" || fail "not 3 cells recorded: $info"
  grep -q "failed:" <<<"$info" && fail "the cell was recorded as failed: $info"
  log=$("$cohflow" calibrate "$calibrate_prm" --output "$dir" --resume --quiet 2>&1) ||
    fail "the resume failed: $log"
  if [ -n "$expected" ]; then
    "$numdiff" -q -a 1e-9 -r 1e-7 -s ', \t\n' "$expected" "$dir/table.csv" ||
      fail "the resumed table differs from the uninterrupted one"
  fi
done

# 4. on the fly, 2 ranks: the record of the rounds (rank 0's) fails
sed -e 's/set Tolerance = 0.5/set Tolerance = 0.05\n  set Micro model = closed form/' \
  -e "s|set Table file = table.h5|set Table file = $out/fly_table.h5|" \
  "$(dirname "$0")/flow_on_the_fly_tiny.prm" > "$out/fly.prm"
expect_stopped "$out/fly" on_the_fly.json \
  "cohflow flow: on the fly: cannot write '.*on_the_fly.json': $space" \
  $mpiexec -np 2 "$cohflow" flow "$out/fly.prm"

# 5. a real full disk
disk=$out/disk
mkdir -p "$disk"
if mount -t tmpfs -o size=60k tmpfs "$disk" 2>/dev/null; then
  trap 'umount "$disk"' EXIT
  log=$(timeout 300 $mpiexec -np 2 "$cohflow" flow "$flow_prm" --output "$disk/flow" --quiet 2>&1)
  rc=$?
  [ $rc -eq 1 ] || fail "flow on a full disk: exit $rc instead of 1: $log"
  grep -q "No space left on device" <<<"$log" || fail "flow on a full disk: no reason: $log"
  rm -rf "${disk:?}"/*
  log=$(timeout 300 "$cohflow" table fit "$(dirname "$0")/../../../data/rheology/paper_np1000/table.h5" --output "$disk/t.h5" 2>&1)
  rc=$?
  [ $rc -eq 2 ] || fail "table fit on a full disk: exit $rc instead of 2: $log"
  grep -q "No space left on device" <<<"$log" || fail "table fit on a full disk: no reason: $log"
  [ -e "$disk/t.h5" ] && fail "table fit on a full disk left a file"
else
  echo "write_faults: cannot mount a tmpfs here (not root): real full disk not tried"
fi
echo "write_faults: every failed write stopped every rank with its reason"
