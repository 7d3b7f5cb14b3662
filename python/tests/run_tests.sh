#!/usr/bin/env bash
# CTest's python.module: the pytest suite in python/tests/ against the module built in
# BUILD/python, through Debian's interpreter (the one the module was built for; its
# python3-numpy, python3-pytest, python3-openvdb). Usage:
#   run_tests.sh BUILD SOURCE SKIP_REASON PYTHON
# Skips (77) with a notice when the module was not built (SKIP_REASON, from
# cmake/python.cmake) or pytest / numpy are missing. About 10 s.
set -u
BUILD=$1
SRC=$2
REASON=${3:-}
PY=${4:-/usr/bin/python3}
if [ -n "$REASON" ]; then
  echo "fieldvol Python module not built ($REASON): skipped"
  exit 77
fi
for mod in pytest numpy; do
  if ! "$PY" -c "import $mod" 2>/dev/null; then
    echo "$PY has no $mod (scripts/install-deps.sh --test installs python3-$mod): skipped"
    exit 77
  fi
done
export PYTHONPATH="$BUILD/python${PYTHONPATH:+:$PYTHONPATH}"
export FIELDVOL_BIN="$BUILD/bin" FIELDVOL_SOURCE_DIR="$SRC"
cd "$SRC/python/tests" || exit 1
exec "$PY" -m pytest -q -p no:cacheprovider -ra "$SRC/python/tests"
