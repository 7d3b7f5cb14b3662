# Shell helpers of the Blender checks (sourced by tests/cli/blender.sh and
# blender_addon.sh after they set BIN and SRC): exits 77 (CTest's skip) when Blender is
# absent, makes the scratch directory $tmp (removed on exit), and defines
#   blender_check NAME LOG LINES PASSED SCRIPT ARGS...
if ! command -v blender >/dev/null 2>&1; then
  echo "blender not installed: skipped (scripts/install-deps.sh --test installs it)"
  exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# blender_check NAME LOG LINES PASSED SCRIPT ARGS...: runs tests/blender/SCRIPT in
# headless Blender with ARGS, its output in LOG; prints the lines matching the regular
# expression LINES; exits 1 (with the log's tail) unless it succeeds and prints PASSED.
blender_check() {
  local name="$1" log="$2" lines="$3" passed="$4" script="$5"; shift 5
  timeout 600 blender -b --factory-startup --python "$SRC/tests/blender/$script" -- "$@" > "$log" 2>&1
  local rc=$?
  grep -E "$lines" "$log"
  if [ $rc -ne 0 ] || ! grep -q "$passed" "$log"; then
    echo "$name failed (exit $rc); log:"
    tail -30 "$log"
    exit 1
  fi
}
