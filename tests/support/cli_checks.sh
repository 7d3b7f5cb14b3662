# Shell helpers of the CLI checks (sourced by tests/cli/frames.sh and nanovdb.sh, after
# they set BIN, the directory of the tools, and TMP, a scratch directory):
#   fail MESSAGE                        counts a failure in $fails and prints it
#   expect_error NAME TOOL PATTERN ARGS...
#                                       runs $BIN/TOOL ARGS...: it must exit non-zero
#                                       without crashing, PATTERN in its stderr (left in
#                                       $TMP/stderr)
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

expect_error() {
  local name="$1" tool="$2" pattern="$3"; shift 3
  "$BIN/$tool" "$@" >"$TMP/stdout" 2>"$TMP/stderr"
  local rc=$?
  if [ $rc -eq 0 ]; then fail "$name: exit status 0"; fi
  if [ $rc -ge 128 ]; then fail "$name: crashed ($rc)"; fi
  grep -q -- "$pattern" "$TMP/stderr" || { fail "$name: no '$pattern' in the message"; cat "$TMP/stderr"; }
}
