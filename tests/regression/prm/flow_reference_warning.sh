#!/bin/bash
# A converged flow far from its reference says so on stderr (exit 0): the
# default plane at Regularization 1e6 (relative L2 2e4); the same plane at
# the default regularization does not.
# Usage: flow_reference_warning.sh COHFLOW FAR_PRM OUT
set -u
cohflow=$1 far=$2 out=$3
fail() { echo "flow_reference_warning: $*"; exit 1; }
rm -rf "$out"
mkdir -p "$out"
log=$("$cohflow" flow "$far" --output "$out/far" --quiet 2>&1) || fail "exit $?: $log"
grep -q "cohflow flow: warning: converged, but .* (relative L2) from its reference (Bagnold closed form), more than 0.01" <<<"$log" ||
  fail "no warning at Regularization 1e6: $log"
printf 'subsection Scene\n  set Angle = 25\nend\n' > "$out/near.prm"
log=$("$cohflow" flow "$out/near.prm" --output "$out/near" --quiet 2>&1) || fail "exit $?: $log"
grep -q "warning" <<<"$log" && fail "a warning at the default regularization: $log"
echo "flow_reference_warning: a converged flow far from its reference is said to be"
