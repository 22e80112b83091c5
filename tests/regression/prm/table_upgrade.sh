#!/bin/bash
# `cohflow table upgrade`: a table of HDF5's earliest format (no metadata
# checksums) is refused by the other verbs (exit 2, the file and the way
# out named, nothing written); upgraded, it reads, in the checksummed
# format (superblock version 2), with the same CSV export; an existing
# output is kept unless --force.
# Usage: table_upgrade.sh COHFLOW SOURCE_DIR OUT
set -u
cohflow=$1 source=$2 out=$3
fail() { echo "table_upgrade: $*"; exit 1; }
rm -rf "$out" && mkdir -p "$out"
old=$source/tests/coupling/data/table_earliest_format.h5

log=$("$cohflow" table export "$old" --csv "$out/old.csv" 2>&1)
[ $? -eq 2 ] || fail "the old format was not refused with exit 2: $log"
grep -q "earliest format, whose metadata have no checksums" <<<"$log" || fail "no reason: $log"
grep -q "cohflow table upgrade $old --output NEW.h5" <<<"$log" || fail "no way out: $log"
[ -e "$out/old.csv" ] && fail "a refused table was exported"

"$cohflow" table upgrade "$old" --output "$out/new.h5" >/dev/null || fail "upgrade failed"
[ "$(od -An -tu1 -j8 -N1 "$out/new.h5" | tr -d ' ')" = 2 ] || fail "not superblock version 2"
"$cohflow" table export "$out/new.h5" --csv "$out/new.csv" || fail "the upgraded table does not read"
grep -q "^i_index," "$out/new.csv" || fail "no CSV header"

log=$("$cohflow" table upgrade "$old" --output "$out/new.h5" 2>&1)
[ $? -eq 2 ] || fail "an existing output was overwritten without --force: $log"
"$cohflow" table upgrade "$old" --output "$out/new.h5" --force >/dev/null || fail "--force failed"
echo "table_upgrade: refused, upgraded, read"
