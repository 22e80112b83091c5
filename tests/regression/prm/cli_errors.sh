#!/bin/bash
# Command-line errors are refusals before any work: exit 2 (docs/cli.md;
# CLI11's own codes were 105, 106, 109), and an unknown or missing verb is
# called that, with the verbs; --help and --version exit 0.
# Usage: cli_errors.sh COHFLOW
set -u
cohflow=$1
fail() { echo "cli_errors: $*"; exit 1; }

# expect CODE WORDS ARGS...: exit CODE and WORDS on stderr or stdout.
expect() {
  local code=$1 words=$2 log rc
  shift 2
  log=$("$cohflow" "$@" 2>&1)
  rc=$?
  [ $rc -eq "$code" ] || fail "cohflow $*: exit $rc instead of $code: $log"
  grep -q -- "$words" <<<"$log" || fail "cohflow $*: no '$words' in: $log"
}
verbs="info, table, shear, calibrate, flow, dem-flow, verify"
expect 2 "cohflow: unknown verb 'frobnicate'; the verbs are: $verbs" frobnicate
expect 2 "cohflow: a verb is required: $verbs"
expect 2 "cohflow shear: The following argument was not expected: --bogus" shear --bogus
expect 2 "not expected: b.prm" shear a.prm b.prm
expect 2 "cohflow table: a verb is required: info, export, plot, fit, .*closed-form" table
expect 2 "cohflow table: unknown verb 'frob'" table frob
expect 0 "Usage: cohflow" --help
expect 0 "git" --version
echo "cli_errors: every command-line error exits 2 and says what is wrong"
