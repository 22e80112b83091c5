#!/bin/bash
# `cohflow table plot`:
#   1. the closed-form table (q/p and c/p only; packing fraction, Z and a_c
#      NaN) is plotted with what it has: exit 0, a note naming what is
#      missing, every figure written, no word of gnuplot failing;
#   2. a failed write of a picture (COHFLOW_FAULT_WRITE) is reported with
#      its reason and leaves no such picture; an output directory another
#      live run holds (its lock) is refused with exit 2, nothing written;
#   3. on a real full disk (a 60 KiB tmpfs, when this user may mount one):
#      exit 1 with the reason, and every PNG left is complete (gnuplot
#      exits 0 with a truncated picture there).
# Usage: table_plot.sh COHFLOW SOURCE_DIR OUT
set -u
cohflow=$1 source=$2 out=$3
fail() { echo "table_plot: $*"; exit 1; }
rm -rf "$out"
mkdir -p "$out"
closed=$source/data/rheology/closed_form_paper.h5
campaign=$source/data/rheology/paper_np1000/table.h5

# A PNG ends with its IEND chunk.
complete() { [ "$(tail -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 49454e44ae426082 ]; }

# 1. NaN quantities
log=$("$cohflow" table plot "$closed" --output "$out/closed" 2>&1) ||
  fail "the closed-form table: exit $?: $log"
grep -q "has no finite packing_fraction, coordination, coordination_interval, anisotropy" <<<"$log" ||
  fail "no note of the missing quantities: $log"
grep -qi "gnuplot" <<<"$log" && fail "gnuplot blamed: $log"
for f in fig3a_q_over_p fig3b_packing_fraction fig4_cohesion fig5_texture \
         fig6_collapse fig7_q_over_p_vs_Ic; do
  [ -f "$out/closed/$f.png" ] || fail "no $f.png for the closed-form table"
  complete "$out/closed/$f.png" || fail "$f.png is incomplete"
done
grep -q "no finite packing_fraction in the table" "$out/closed/fig3b_packing_fraction.gp" ||
  fail "fig3b does not say why it is empty"

# 2. an injected failed write
log=$(COHFLOW_FAULT_WRITE=fig4_cohesion.png "$cohflow" table plot "$campaign" --output "$out/fault" 2>&1)
rc=$?
[ $rc -eq 1 ] || fail "a failed write of fig4: exit $rc instead of 1: $log"
grep -q "cannot write '.*fig4_cohesion.png': No space left on device" <<<"$log" ||
  fail "a failed write of fig4: no reason: $log"
[ -e "$out/fault/fig4_cohesion.png" ] && fail "a failed write of fig4 left the file"
[ -f "$out/fault/fig5_texture.png" ] || fail "the other figures were not written"

# 2b. a directory held by another live process: refused, nothing written
held=$out/held
mkdir -p "$held"
sleep 60 &
holder=$!
printf 'pid %s\nhost %s\nsince now\ncommand another run\n' "$holder" "$(hostname)" \
  > "$held/.cohflow.lock"
log=$("$cohflow" table plot "$campaign" --output "$held" 2>&1)
rc=$?
kill "$holder" 2>/dev/null
[ $rc -eq 2 ] || fail "a held directory: exit $rc instead of 2: $log"
grep -q "is in use by another run" <<<"$log" || fail "a held directory: no holder named: $log"
ls "$held"/*.png >/dev/null 2>&1 && fail "a held directory was written into"

# 3. a real full disk
disk=$out/disk
mkdir -p "$disk"
if mount -t tmpfs -o size=60k tmpfs "$disk" 2>/dev/null; then
  trap 'umount "$disk"' EXIT
  # Room for the data and a script, not for a whole picture.
  head -c 45000 /dev/zero > "$disk/filler"
  log=$("$cohflow" table plot "$campaign" --output "$disk/figures" 2>&1)
  rc=$?
  [ $rc -eq 1 ] || fail "plot on a full disk: exit $rc instead of 1: $log"
  grep -q "\.tmp\." <<<"$log" && fail "plot on a full disk: a temporary name in: $log"
  grep -q "full disk\|No space left on device" <<<"$log" ||
    fail "plot on a full disk: no reason: $log"
  for png in "$disk"/figures/*.png; do
    [ -e "$png" ] || continue
    complete "$png" || fail "plot on a full disk left an incomplete $png"
  done
else
  echo "table_plot: cannot mount a tmpfs here (not root): real full disk not tried"
fi
echo "table_plot: NaN quantities skipped with a note, a held directory refused, failed writes leave no picture"
