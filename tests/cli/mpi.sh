#!/usr/bin/env bash
# The tools on MPI ranks: bash mpi.sh BIN_DIR SOURCE_DIR (CTest label `mpi`)
# `mpirun -np 2 voxelize` writes the file one voxelize run writes
# (tests/support/vdb_identity.sh), for fig1a (several objects, colour and geometry) and
# the smoke, and the files of a --frames sequence; `mpirun -np 2 render` the same image bit for bit (direct, with the adaptive
# anti-aliasing and depth, and indirect), and a --frames sequence. A failing rank stops every rank with the
# message once, a non-zero exit and no output file: an unwritable output and a bad
# scene (every rank fails) and tests/data/corner_overflow.cvg (only rank 1 fails).
# Skips (77) with a notice when the tools are built without MPI or mpirun is missing.
# The launcher is $FIELDVOL_MPIEXEC (cmake/mpi.cmake), run with 2 ranks as root on a
# 2-core machine: --allow-run-as-root --oversubscribe.
set -u
BIN="$1"
SRC="$2"
SCENES="$SRC/data/scenes"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
source "$SRC/tests/support/cli_checks.sh"   # fail, expect_error
source "$SRC/tests/support/vdb_identity.sh" # same_vdb

if ! "$BIN/voxelize" --mpi-info | grep -q "built with MPI support"; then
  echo "NOTICE: fieldvol built without MPI (libopenmpi-dev): the MPI checks are skipped"
  "$BIN/voxelize" --mpi-info
  exit 77
fi
MPIEXEC="${FIELDVOL_MPIEXEC:-$(command -v mpirun)}"
if [ -z "$MPIEXEC" ] || [ ! -x "$MPIEXEC" ]; then
  echo "NOTICE: no mpirun (openmpi-bin): the MPI checks are skipped"
  exit 77
fi
mpi2() { "$MPIEXEC" -np 2 --allow-run-as-root --oversubscribe "$@"; }
# A sanitizer build (FIELDVOL_SANITIZE): OpenMPI's own allocations outlive MPI_Finalize,
# so LeakSanitizer is off here (tests/cli/bricks.sh checks the parts' code for leaks).
# gcc links ASan's runtime as a library, clang into the executable.
if ldd "$BIN/voxelize" 2>/dev/null | grep -q libasan || grep -q -a __asan_init "$BIN/voxelize"; then
  echo "NOTICE: sanitizer build: leak detection off under mpirun (OpenMPI's allocations)"
  export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"
fi

# voxelize: 1 process against 2 ranks.
for case in "fig1a.cvg --res 96" "smoke.cvg --res 80" "fig1a.cvg --res 64 --store-fields F"; do
  set -- $case
  scene="$SCENES/$1"; shift
  rm -f "$TMP/one.vdb" "$TMP/two.vdb"
  "$BIN/voxelize" "$scene" "$@" -q -o "$TMP/one.vdb" || fail "voxelize $case"
  mpi2 "$BIN/voxelize" "$scene" "$@" -q -o "$TMP/two.vdb" >"$TMP/mpi.out" 2>&1 ||
    { fail "mpirun voxelize $case"; cat "$TMP/mpi.out"; }
  same_vdb "voxelize $case on 2 ranks" "$TMP/one.vdb" "$TMP/two.vdb"
done

# voxelize --frames: the frames dealt to the ranks, each the file one process writes.
"$BIN/voxelize" "$SRC/tests/data/moving_ball.cvg" --frames 1-3 --res 40 -q -o "$TMP/seq.vdb" || fail "voxelize --frames"
mpi2 "$BIN/voxelize" "$SRC/tests/data/moving_ball.cvg" --frames 1-3 --res 40 -q -o "$TMP/mseq.vdb" >"$TMP/mpi.out" 2>&1 ||
  { fail "mpirun voxelize --frames"; cat "$TMP/mpi.out"; }
for f in 1 2 3; do same_vdb "voxelize --frames on 2 ranks, frame $f" "$TMP/seq_000$f.vdb" "$TMP/mseq_000$f.vdb"; done

# render: 1 process against 2 ranks, the same bytes.
"$BIN/voxelize" "$SCENES/fig1a.cvg" --res 48 -q -o "$TMP/grid.vdb" || fail "voxelize for render"
# Images of 12 tiles or more (render/pixel_deal.h: 32^2 pixels each), so both ranks get some.
for case in "--res 128x96" "--res 128x96 --anti-alias --max-spp 4 --depth" "--res 128x128 --anti-alias --max-spp 4 --volume $TMP/grid.vdb"; do
  rm -f "$TMP/one.exr" "$TMP/two.exr"
  "$BIN/render" "$SCENES/fig1a.cvg" $case -q -o "$TMP/one.exr" || fail "render $case"
  # Dealt dynamically (which rank renders what depends on the timing), then in turns
  # (cli/mpi_session.h: each rank surely renders half the tiles, other ones in pass 2).
  for deal in dynamic turns; do
    rm -f "$TMP/two.exr"
    FIELDVOL_MPI_DEAL=$deal mpi2 -x FIELDVOL_MPI_DEAL "$BIN/render" "$SCENES/fig1a.cvg" $case -q -o "$TMP/two.exr" >"$TMP/mpi.out" 2>&1 ||
      { fail "mpirun render $case ($deal)"; cat "$TMP/mpi.out"; }
    cmp -s "$TMP/one.exr" "$TMP/two.exr" || fail "render $case: 2 ranks' image ($deal deal) differs"
  done
done

# render --frames: the frames dealt to the ranks, each the file one process writes.
"$BIN/render" "$SRC/tests/data/moving_ball.cvg" --frames 1-4 --res 40x40 -q -o "$TMP/one.png" || fail "render --frames"
for deal in dynamic turns; do
  rm -f "$TMP"/two_*.png
  FIELDVOL_MPI_DEAL=$deal mpi2 -x FIELDVOL_MPI_DEAL "$BIN/render" "$SRC/tests/data/moving_ball.cvg" --frames 1-4 --res 40x40 -q -o "$TMP/two.png" >"$TMP/mpi.out" 2>&1 ||
    { fail "mpirun render --frames ($deal)"; cat "$TMP/mpi.out"; }
  for f in 1 2 3 4; do
    cmp -s "$TMP/one_000$f.png" "$TMP/two_000$f.png" || fail "render --frames ($deal deal): frame $f differs"
  done
done

# A failing rank: every rank stops, one message (from rank 0), exit non-zero, no file.
# mpi_error NAME PATTERN OUTPUT TOOL ARGS...
mpi_error() {
  local name="$1" pattern="$2" out="$3" tool="$4"; shift 4
  rm -f "$out"
  mpi2 "$BIN/$tool" "$@" -o "$out" >"$TMP/stdout" 2>"$TMP/stderr"
  local rc=$?
  [ $rc -ne 0 ] || fail "$name: exit status 0"
  local n
  n=$(grep -c "^$tool: error:" "$TMP/stderr")
  [ "$n" -eq 1 ] || { fail "$name: $n error messages, not 1"; cat "$TMP/stderr"; }
  grep -q -- "$pattern" "$TMP/stderr" || { fail "$name: no '$pattern' in the message"; cat "$TMP/stderr"; }
  [ -e "$out" ] && fail "$name: left $out"
  if [ -d "$(dirname "$out")" ] && ls -a "$(dirname "$out")" | grep -q '\.tmp\.'; then
    fail "$name: left a temporary file"
  fi
}
printf 'object o { opacity = nope }\nscene = o\n' >"$TMP/bad.cvg"
mpi_error "voxelize, bad scene" "bad.cvg:1:22" "$TMP/x.vdb" voxelize "$TMP/bad.cvg" --res 32
mpi_error "voxelize, unwritable output" "cannot write '/nonexistent/x.vdb'" /nonexistent/x.vdb voxelize "$SCENES/fig1a.cvg" --res 32
mpi_error "voxelize, rank 1 fails" "rank 1: non-finite values" "$TMP/x.vdb" voxelize "$SRC/tests/data/corner_overflow.cvg" --res 512
mpi_error "render, bad scene" "bad.cvg:1:22" "$TMP/x.png" render "$TMP/bad.cvg"
mpi_error "render, unwritable output" "/nonexistent" /nonexistent/x.png render "$SCENES/fig1a.cvg" --res 16x16
# A rank failing inside the render, while rank 0 deals tiles with it: MPI_Abort ends
# the job (within the test's time limit: no rank left waiting).
FIELDVOL_TEST_FAIL_RANK=1 mpi_error "render, rank 1 fails mid-render" "rank 1: injected failure" "$TMP/x.png" render "$SCENES/fig1a.cvg" --res 64x64
mpi_error "voxelize, --brick under mpirun" "under mpirun each rank is a part" "$TMP/x.vdb" voxelize "$SCENES/fig1a.cvg" --res 32 --brick 0/2

if [ "$fails" -ne 0 ]; then echo "$fails failure(s)"; exit 1; fi
echo "mpi: all checks passed"
