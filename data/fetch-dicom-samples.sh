#!/usr/bin/env bash
# Fetch real DICOM files from Debian's python3-pydicom package (pydicom's own test files;
# pydicom is MIT-licensed, the files' origins are in the package's
# pydicom/data/test_files/README.txt) into data/dicom/ without installing anything:
#   CT5N/       a real CT series, 5 slices of 16 x 16 (downsampled), 2.5 mm apart
#   CT2/        4 CT slices of one series that are not evenly spaced (a refused series)
#   CT_small.dcm, MR_small.dcm                 single uncompressed slices
#   MR_small_RLE.dcm, MR_small_jpeg_ls_lossless.dcm, MR_small_jp2klossless.dcm
#                                              MR_small losslessly compressed three ways
#   SC_rgb_small_odd.dcm                       an RGB image (not a volume: refused)
#   README.txt                                 pydicom's description of the files
# Not committed (see .gitignore); the tests that use them are skipped when missing.
#   data/fetch-dicom-samples.sh       (needs apt-get and dpkg-deb; no root needed)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out="$here/dicom"
if [ -f "$out/CT5N/3353" ] && [ -f "$out/SC_rgb_small_odd.dcm" ]; then
  echo "fetch-dicom-samples: $out already present"
  exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$here/deb-extract.sh"
deb_extract fetch-dicom-samples python3-pydicom "$tmp/x" || exit 1
src="$tmp/x/usr/lib/python3/dist-packages/pydicom/data/test_files"
mkdir -p "$tmp/dicom"
cp -r "$src/dicomdirtests/98892001/CT5N" "$src/dicomdirtests/77654033/CT2" "$tmp/dicom/"
for f in CT_small.dcm MR_small.dcm MR_small_RLE.dcm MR_small_jpeg_ls_lossless.dcm \
         MR_small_jp2klossless.dcm SC_rgb_small_odd.dcm README.txt; do
  cp "$src/$f" "$tmp/dicom/"
done
rm -rf "$out"
mv "$tmp/dicom" "$out"
echo "fetch-dicom-samples: wrote $out"
