#!/bin/bash
# `cohflow verify` on the shipped Bo = 40 plane, whose DEM layer stays at
# rest (data/verification/plane_bo40) while the continuum flows: the
# comparison says so ("DISAGREE: the DEM layer is at rest"), and its
# relative errors are null in verify.json, not ratios to a zero velocity.
# Usage: verify_at_rest.sh COHFLOW SOURCE_DIR OUT
set -u
cohflow=$1 source=$2 out=$3
fail() { echo "verify_at_rest: $*"; exit 1; }
rm -rf "$out"
cd "$source" || fail "no source directory"
log=$("$cohflow" verify data/scenes/verify/plane_bo40.prm --output "$out" --quiet 2>&1) ||
  fail "verify failed: $log"
grep -q "DISAGREE: the DEM layer is at rest .* and the continuum flows" "$out/verify.txt" ||
  fail "no at-rest verdict: $(cat "$out/verify.txt")"
for key in '"dem_at_rest": true' '"continuum_at_rest": false' '"l2_error": null' \
  '"flux_error": null' '"velocity_error": null' '"plug_dem": null'; do
  grep -qF "$key" "$out/verify.json" || fail "verify.json lacks $key"
done
echo "verify_at_rest: the layer at rest is reported as such"
