# Shared by shear_signal.sh and calibrate_signal.sh (sourced; they define
# fail, cohflow, prm, pid, mpiexec).

# Every file of $1 with its modification time.
stamps() { find "$1" -type f -printf '%P %T@\n' | sort; }

# expect_second_writer_refused VERB DIR: with the run $pid holding DIR, a
# second `cohflow VERB` there (--force and, on 2 ranks with $mpiexec,
# --resume) exits 2 naming the directory, pid and host, and touches nothing.
expect_second_writer_refused() {
  local verb=$1 dir=$2 before second rc host
  host=$(hostname)
  before=$(stamps "$dir")
  second=$("$cohflow" "$verb" "$prm" --output "$dir" --force --quiet 2>&1)
  rc=$?
  [ $rc -eq 2 ] || fail "a second writer was not refused (exit $rc): $second"
  grep -qF "output directory '$dir' is in use by another run (pid $pid on host $host" <<<"$second" ||
    fail "the refusal does not name the directory, pid $pid and host $host: $second"
  if [ -n "$mpiexec" ]; then
    second=$(timeout 120 $mpiexec -np 2 "$cohflow" "$verb" "$prm" \
      --output "$dir" --resume --quiet 2>&1)
    rc=$?
    [ $rc -eq 2 ] || fail "a second writer on 2 ranks was not refused (exit $rc): $second"
    grep -qF "(pid $pid on host $host" <<<"$second" ||
      fail "the 2-rank refusal does not name the holder: $second"
  fi
  [ "$(stamps "$dir")" = "$before" ] || fail "a refused writer touched $dir"
}

# The resume command a stopped run printed on stderr ($1), without
# "cohflow".
printed_resume_command() {
  grep -o "continue with: cohflow .*" <<<"$1" | sed 's/^continue with: cohflow //'
}

# expect_nothing_to_resume VERB DIR: --resume on the finished run in DIR
# exits 0, says so and rewrites nothing.
expect_nothing_to_resume() {
  local verb=$1 dir=$2 before said rc
  before=$(stamps "$dir")
  sleep 0.02 # a rewrite would have a later time stamp
  said=$("$cohflow" "$verb" "$prm" --output "$dir" --resume --quiet 2>&1)
  rc=$?
  [ $rc -eq 0 ] || fail "--resume on a finished run: exit $rc: $said"
  grep -qF "nothing to resume: the run in '$dir' is finished" <<<"$said" ||
    fail "--resume on a finished run does not say so: $said"
  [ "$(stamps "$dir")" = "$before" ] || fail "--resume rewrote a finished run"
}
