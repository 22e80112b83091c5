#!/bin/bash
# Every shipped verification case (data/scenes/verify/) runs from a clean
# checkout on its shipped DEM flow (data/verification/; a case whose DEM
# flow is still running, kept in data/studies_in_progress/, is skipped and
# named): exit 0, every
# output written, and errors that are finite numbers, or null with the DEM
# layer reported at rest. The numbers themselves are docs/verify.md's.
# Usage: verify_shipped.sh COHFLOW SOURCE_DIR OUT
set -u
cohflow=$1 source=$2 out=$3
fail() { echo "verify_shipped: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out"
cd "$source" || fail "no source directory"
n=0
for prm in data/scenes/verify/*.prm; do
  name=$(basename "$prm" .prm)
  dem=$(sed -n 's/^ *set DEM result *= *//p' "$prm")
  if [ ! -f "$dem/summary.json" ] || [ -f "$dem/checkpoint.bin" ]; then
    echo "verify_shipped: $name skipped: its DEM flow $dem is not finished"
    continue
  fi
  log=$("$cohflow" verify "$prm" --output "$out/$name" --quiet 2>&1) || fail "$name: $log"
  for f in verify.json verify.txt comparison.csv overlay.png local_mu.png; do
    [ -s "$out/$name/$f" ] || fail "$name: no $f"
  done
  json=$out/$name/verify.json
  if grep -qF '"dem_at_rest": true' "$json"; then
    grep -qF '"l2_error": null' "$json" || fail "$name: at rest with an L2 error"
  else
    grep -qE '"l2_error": [0-9.e+-]+,' "$json" || fail "$name: no finite L2 error"
    grep -qE '"slip_dem": [0-9.e+-]+,' "$json" || fail "$name: no wall slip"
  fi
  n=$((n + 1))
done
[ $n -ge 9 ] || fail "only $n cases"
echo "verify_shipped: $n cases ran on their shipped DEM flows"
