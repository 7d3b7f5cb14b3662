# The identity of two voxelize outputs (sourced by tests/cli/bricks.sh and mpi.sh, after
# cli_checks.sh, with BIN and TMP set):
#   same_vdb NAME A.vdb B.vdb   the files are the same bytes after OpenVDB's header (its
#                               57 bytes end with the file's random UUID); vdbtools diff
#                               finds no difference at all (--tolerance 0) and vdbtools
#                               info --json the same grids, counts, bounds, memory and
#                               metadata
same_vdb() {
  local name="$1" a="$2" b="$3"
  [ -s "$a" ] && [ -s "$b" ] || { fail "$name: $a or $b missing"; return; }
  cmp -s -i 57 "$a" "$b" || fail "$name: $b differs from $a after the header"
  "$BIN/vdbtools" diff "$a" "$b" --tolerance 0 >"$TMP/diff.txt" 2>&1 ||
    { fail "$name: vdbtools diff finds a difference"; cat "$TMP/diff.txt"; }
  "$BIN/vdbtools" info "$a" --json | grep -v '"file":' >"$TMP/info_a.json"
  "$BIN/vdbtools" info "$b" --json | grep -v '"file":' >"$TMP/info_b.json"
  cmp -s "$TMP/info_a.json" "$TMP/info_b.json" ||
    { fail "$name: vdbtools info differs"; diff "$TMP/info_a.json" "$TMP/info_b.json" | head -20; }
}
