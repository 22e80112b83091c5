#!/bin/bash
# On-the-fly calibration on 1 and on 2 ranks (the continuum distributed,
# the cells farmed out over the ranks): the same cells, the same table, the
# same profile and the same exit status.
# Usage: on_the_fly_ranks.sh COHFLOW PRM OUT NUMDIFF MPIEXEC
set -u
cohflow=$1 prm=$2 out=$3 numdiff=$4 mpiexec=$5
fail() { echo "on_the_fly_ranks: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out/serial" "$out/ranks" || fail "cannot create $out"
(cd "$out/serial" && "$cohflow" flow "$prm" --output run --quiet 2>err.txt)
serial=$?
(cd "$out/ranks" && $mpiexec -np 2 "$cohflow" flow "$prm" --output run --quiet 2>err.txt)
ranks=$?
[ "$serial" = "$ranks" ] || fail "exit $serial on 1 rank, $ranks on 2"
[ "$serial" -le 1 ] || fail "exit $serial: $(cat "$out/serial/err.txt")"
for d in serial ranks; do
  "$cohflow" table export "$out/$d/table.h5" --csv "$out/$d/table.csv" ||
    fail "cannot export the $d table"
done
# Cell results are bit-identical whatever rank ran them.
cmp -s "$out/serial/table.csv" "$out/ranks/table.csv" ||
  fail "the tables differ: $(diff "$out/serial/table.csv" "$out/ranks/table.csv" | head -5)"
[ "$(grep -c -v 'not run' "$out/serial/table.csv")" -ge 3 ] || fail "fewer than 2 cells were run"
"$numdiff" -q -a 1e-10 -r 1e-8 -s ', \t\n' "$out/serial/run/profile.csv" "$out/ranks/run/profile.csv" ||
  fail "the profiles differ"
echo "on_the_fly_ranks: same table and profile on 1 and 2 ranks"
