#!/bin/bash
# `cohflow bench`, run from the repository root (study files name scenes by
# relative path):
#   1. a shear study (3 settings, one at a time): study.csv has a finite
#      row per setting and quantity, one PNG per quantity, every point a
#      cost.json; the reference's total error is its own noise;
#   2. interrupted studies recompute nothing: with one point's results and
#      the study's tables gone, --resume reruns that point only;
#   3. a flow study: the Bagnold plane's error falls with the mesh (order
#      2 in L2: a factor > 3 per refinement);
#   3b. `table subsample` and the calibration cost a flow on a table
#      reports;
#   4. a kernels study: the benchmark's line and the machine description;
#   5. a bad factor entry and a bad value are refused before any run,
#      naming the study file and the factor.
# Usage: bench_checks.sh COHFLOW SOURCE_DIR OUT
set -u
cohflow=$1 source=$2 out=$3
fail() { echo "bench_checks: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out"
cd "$source" || fail "no source directory $source"
prm=tests/regression/prm

# 1.
"$cohflow" bench $prm/bench_shear_tiny.prm --output "$out/shear" --quiet ||
  fail "the shear study failed"
rows=$(grep -c '^"' "$out/shear/study.csv")
[ "$rows" -eq 6 ] || fail "study.csv has $rows rows, not 3 settings x 2 quantities"
grep '^"' "$out/shear/study.csv" | grep -qiE 'nan|inf' && fail "non-finite numbers in study.csv"
for q in q_over_p packing_fraction; do
  [ -s "$out/shear/study_$q.png" ] || fail "no study_$q.png"
done
for p in reference h=0.004 strain=1.5; do
  grep -q '"cpu_seconds": [0-9.e+-]*[1-9]' "$out/shear/points/$p/cost.json" ||
    fail "no positive CPU time in points/$p/cost.json"
done
awk -F, '$1 == "\"reference\"" && $3 == "q_over_p" {
  if ($9 != $7 || $6 != 0) { print "reference total error " $9 " is not its noise " $7; exit 1 } }' \
  "$out/shear/study.csv" || fail "the reference's error"

# 2.
cp "$out/shear/points/reference/summary.json" "$out/reference_summary.json"
rm -f "$out/shear/study.csv" "$out/shear/points/h=0.004/summary.json"
log=$("$cohflow" bench $prm/bench_shear_tiny.prm --output "$out/shear" --resume 2>&1) ||
  fail "--resume failed: $log"
reused=$(echo "$log" | grep -c 'finished, reused')
[ "$reused" -eq 2 ] || fail "--resume reused $reused settings, not 2: $log"
cmp -s "$out/reference_summary.json" "$out/shear/points/reference/summary.json" ||
  fail "--resume rewrote a finished setting"
[ -f "$out/shear/points/h=0.004/summary.json" ] || fail "the missing setting was not rerun"
log=$("$cohflow" bench $prm/bench_shear_tiny.prm --output "$out/shear" --resume 2>&1)
echo "$log" | grep -q 'nothing to resume' || fail "a finished study was rerun: $log"

# 3.
"$cohflow" bench $prm/bench_flow_tiny.prm --output "$out/flow" --quiet ||
  fail "the flow study failed"
awk -F, '/^"r=/ { e[++n] = $9 } END {
  if (n != 3) { print n " settings"; exit 1 }
  for (k = 2; k <= n; ++k) if (!(e[k - 1] > 3 * e[k])) { print "error " e[k - 1] " -> " e[k]; exit 1 } }' \
  "$out/flow/study.csv" || fail "the Bagnold error does not fall at order 2"

# 3b. A flow on a DEM table counts the table's cells in cost.json; a
#     sub-sampled table (fewer I nodes) has fewer cells and costs less.
"$cohflow" table subsample data/rheology/paper_np1000_history/table.h5 \
  --I-values 0.01,0.03,0.1,0.2,0.35 --include-not-converged \
  --output "$out/cells20.h5" > "$out/subsample.log" 2>&1 || fail "table subsample: $(cat "$out/subsample.log")"
grep -q 'grid: 5 I x 4 eta x 1 replicas = 20 cells; 20 run' "$out/subsample.log" ||
  fail "the sub-sampled table: $(head -3 "$out/subsample.log")"
"$cohflow" table subsample data/rheology/paper_np1000_history/table.h5 \
  --I-values 0.004 --output "$out/none.h5" > /dev/null 2>&1
[ $? -eq 2 ] || fail "a value that is not a node was not refused"
"$cohflow" flow data/scenes/inclined_plane_dem.prm --output "$out/dem_flow" --quiet ||
  fail "the README scene failed"
full=$(sed -n 's/.*"calibration_cpu_seconds": \([0-9.e+]*\).*/\1/p' "$out/dem_flow/cost.json")
awk -v c="$full" 'BEGIN { exit !(c > 17000 && c < 17400) }' ||
  fail "calibration CPU $full is not the shipped table's 17182 s"

# 4.
"$cohflow" bench $prm/bench_kernels_tiny.prm --output "$out/kernels" --quiet ||
  fail "the kernels study failed"
grep -q 'BM_RheologyLookup/1' "$out/kernels/kernels.txt" || fail "no benchmark line"
grep -q '^CPU' "$out/kernels/machine.txt" || fail "no machine description"

# 5.
for bad in bench_bad_entry:'Time stepp' bench_bad_value:"'fast'"; do
  file=${bad%%:*} words=${bad#*:}
  log=$("$cohflow" bench $prm/$file.prm --output "$out/$file" --quiet 2>&1)
  rc=$?
  [ $rc -eq 2 ] || fail "$file: exit $rc, not 2: $log"
  echo "$log" | grep -q "$file.prm.*Factor 1.*$words" || fail "$file: message $log"
  [ -z "$(ls -A "$out/$file" 2>/dev/null)" ] || fail "$file: a refused study wrote files"
done
echo "bench_checks: all passed"
