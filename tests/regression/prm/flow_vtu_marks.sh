#!/bin/bash
# The ParaView output marks where values are the numerics', not the flow's:
# every .vtu piece of a channel run has the fields at_pressure_floor and
# ic_clamped beside the flow's (shear_rate, pressure, inertial_number,
# viscosity, shear_stress).
# Usage: flow_vtu_marks.sh COHFLOW PRM OUT
set -u
cohflow=$1 prm=$2 out=$3
fail() { echo "flow_vtu_marks: $*"; exit 1; }
rm -rf "$out"
log=$("$cohflow" flow "$prm" --output "$out" --quiet 2>&1) || fail "flow failed: $log"
n=0
for vtu in "$out"/solution_*.vtu; do
  for field in shear_rate pressure inertial_number viscosity shear_stress \
    at_pressure_floor ic_clamped; do
    grep -q "Name=\"$field\"" "$vtu" || fail "$vtu has no field $field"
  done
  n=$((n + 1))
done
[ $n -gt 0 ] || fail "no .vtu written"
echo "flow_vtu_marks: $n pieces carry the marks"
