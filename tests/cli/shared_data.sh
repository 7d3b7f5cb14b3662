#!/usr/bin/env bash
# The third-party files beside the project (../shared/data, see its README.md): are they
# there, and does OpenVDB's own vdb_print read every .vdb among them? The other tests
# check our tools on these files only when they are present, and print a notice
# otherwise; this test makes their absence visible in CTest's summary (Skipped, exit 77)
# instead of leaving it inside the output of passing tests.
#   bash shared_data.sh BIN_DIR SOURCE_DIR
set -u
SRC="$2"
DATA="$SRC/../shared/data"
if [ ! -d "$DATA/vdb" ]; then
  echo "skipped: ../shared/data not present: the third-party file checks of cli.render,"
  echo "cli.vdbtools and VdbDataset.ThirdPartyFiles did not run"
  exit 77
fi
command -v vdb_print >/dev/null || { echo "skipped: vdb_print (libopenvdb-tools) not installed"; exit 77; }
fails=0
n=0
for f in "$DATA"/vdb/*.vdb; do
  n=$((n + 1))
  out=$(timeout 60 vdb_print "$f" 2>&1) || { echo "FAIL: vdb_print cannot read $f: $out"; fails=$((fails + 1)); }
done
[ "$n" -ge 6 ] || { echo "FAIL: expected the 6 .vdb files of ../shared/data/README.md, found $n"; fails=$((fails + 1)); }
[ -f "$DATA/volumes/tooth.nrrd" ] || { echo "FAIL: ../shared/data/volumes/tooth.nrrd missing"; fails=$((fails + 1)); }
echo "shared_data: $n third-party .vdb files read by vdb_print, $fails failure(s)"
[ "$fails" -eq 0 ]
