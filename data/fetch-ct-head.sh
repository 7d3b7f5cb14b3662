#!/usr/bin/env bash
# Fetch the real head CT of Debian's invesalius-examples package (ProMED CT 0051, GPL-2)
# into data/ct/ without installing anything: data/ct/head.raw (little-endian int16
# Hounsfield units, 256 x 256 x 108, x fastest) and data/ct/head.nhdr (a detached NRRD
# header: spacing 0.957 x 0.957 x 1.5 mm, in millimetres). Not committed (see
# .gitignore); the figure scenes that use it are skipped when it is missing.
#   data/fetch-ct-head.sh            (needs apt-get, dpkg-deb and tar; no root needed)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out="$here/ct"
if [ -f "$out/head.raw" ] && [ -f "$out/head.nhdr" ]; then
  echo "fetch-ct-head: $out/head.nhdr already present"
  exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$here/deb-extract.sh"
deb_extract fetch-ct-head invesalius-examples "$tmp/x" || exit 1
inv="$tmp/x/usr/share/doc/invesalius-examples/examples/Cranium.inv3"
mkdir -p "$tmp/inv"
tar -xzf "$inv" -C "$tmp/inv"
matrix=$(find "$tmp/inv" -name matrix.dat | head -1)
size=$(stat -c %s "$matrix")
if [ "$size" != 14155776 ]; then
  echo "fetch-ct-head: matrix.dat has $size bytes, expected 14155776 (256x256x108 int16)" >&2
  exit 1
fi
mkdir -p "$out"
cp "$matrix" "$out/head.raw.tmp" && mv "$out/head.raw.tmp" "$out/head.raw"
cat > "$out/head.nhdr" <<'HDR'
NRRD0004
# Head CT from Debian's invesalius-examples (Cranium.inv3, ProMED CT 0051, GPL-2).
# Hounsfield units; spacing in millimetres.
type: int16
dimension: 3
sizes: 256 256 108
space dimension: 3
space directions: (0.9570312,0,0) (0,0.9570312,0) (0,0,1.5)
space origin: (0,0,0)
endian: little
encoding: raw
data file: head.raw
HDR
echo "fetch-ct-head: wrote $out/head.raw and $out/head.nhdr"
