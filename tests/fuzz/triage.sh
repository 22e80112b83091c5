#!/bin/bash
# Sorts fuzzer findings by where they happen: for each artifact, runs the
# target on it and prints the kind of error and the first stack frame that
# is not the sanitizer's or the C library's (libhdf5: HDF5's own decoding of
# a damaged file; cohflow: ours, to fix).
#   tests/fuzz/triage.sh build-fuzz/tests/fuzz/fuzz_table_reader ARTIFACT...
set -u
target=$1
shift
export ASAN_OPTIONS=${ASAN_OPTIONS:-allocator_may_return_null=1:detect_leaks=0}
for artifact in "$@"; do
  report=$("$target" -detect_leaks=0 "$artifact" 2>&1)
  kind=$(echo "$report" | sed -n 's/.*ERROR: [A-Za-z]*Sanitizer: \([A-Za-z-]*\).*/\1/p' | head -1)
  [ -z "$kind" ] && echo "$report" | grep -q 'deadly signal' && kind=signal
  frame=$(echo "$report" | grep -E '^ +#[0-9]+ ' |
    grep -vE 'interceptor|asan_|libc\.so|libc-start|__mem(cpy|move)|sysdeps|in str(n)?dup |in (malloc|calloc|realloc|free) |operator (new|delete)' |
    head -1 | sed -E 's/^ +#[0-9]+ 0x[0-9a-f]+ +//')
  where=cohflow
  echo "$frame" | grep -qE '(^| )H5|libhdf5' && where=libhdf5
  if [ -z "$kind" ]; then kind="none on rerun"; where=-; fi
  frame=$(echo "$frame" | sed -E 's/\(BuildId: [0-9a-f]+\)//; s/std::__cxx11::basic_string<char, std::char_traits<char>, std::allocator<char> >/std::string/g' | cut -c1-110)
  printf '%-10s %-28s %s  %s\n' "$where" "$kind" "$(basename "$artifact")" "$frame"
done
