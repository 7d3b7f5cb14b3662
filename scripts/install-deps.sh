#!/usr/bin/env bash
# Installs what fieldvol needs on Debian 12, as root. Usage:
#   scripts/install-deps.sh          build and run dependencies
#   scripts/install-deps.sh --test   also the peers the test suite checks against
set -euo pipefail
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: run as root (apt-get install)" >&2
  exit 1
fi
packages=(
  build-essential cmake pkg-config
  libopenvdb-dev libboost-dev      # OpenVDB 10 (its headers need Boost, not declared by Debian)
  libtbb-dev                       # TBB: parallel voxelisation and rendering
  gnuplot-nox                      # the plot of vdbtools bench
  libopenexr-dev                   # OpenEXR: float image output
  libglm-dev                       # GLM: vector maths in the renderer
  libpng-dev                       # libpng: 8-bit image output
  zlib1g-dev                       # zlib: gzip-encoded NRRD, compressed MetaImage and VTK volumes
  libgdcm-dev                      # GDCM: DICOM series (optional at build time; without it, no DICOM)
  libnanovdb-dev                   # NanoVDB headers: .nvdb output (optional at build time; without it, no .nvdb)
  libcli11-dev                     # CLI11: command-line parsing
  openmpi-bin libopenmpi-dev       # OpenMPI: mpirun voxelize|render (optional at build time; without it, no MPI)
  libgtest-dev libbenchmark-dev    # GoogleTest, Google Benchmark
  libopenvdb-tools                 # vdb_print, vdb_render, vdb_tool: peers and file checks
  pybind11-dev python3-dev python3-numpy  # the Python module (python/; optional at build time)
  libboost-python-dev python3-openvdb     # fieldvol.voxelize_grids: grids to pyopenvdb in memory
)
if [ "${1:-}" = "--test" ]; then
  packages+=(blender)              # the Blender import/render test
  packages+=(povray)               # POV-Ray 3.7: the peer renderer of tests/cli/povray.sh (Figure 5(b))
  packages+=(python3)              # the corrupt-file sweep (tests/cli/corrupt_vdb.sh), fuzz seeds, JSON checks
  packages+=(libnanovdb-tools)     # nanovdb_print: checks the .nvdb files (tests/cli/nanovdb.sh)
  packages+=(python3-pytest)       # the Python module's tests (python/tests/)
  packages+=(clang-14 libclang-rt-14-dev)  # CI's sanitizer build and the libFuzzer targets (fuzz/)
fi
export DEBIAN_FRONTEND=noninteractive
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
if [ "${1:-}" = "--test" ]; then
  # The real head CT for the figure scenes and their tests (not committed; skipped
  # by the tests when it cannot be fetched).
  bash "$(dirname "$0")/../data/fetch-ct-head.sh" ||
    { apt-get update -qq && bash "$(dirname "$0")/../data/fetch-ct-head.sh"; } ||
    echo "install-deps.sh: warning: could not fetch the head CT; its scenes will be skipped" >&2
  # Real DICOM files (pydicom's test files, from Debian's python3-pydicom package; not
  # committed; skipped by the tests when they cannot be fetched).
  bash "$(dirname "$0")/../data/fetch-dicom-samples.sh" ||
    echo "install-deps.sh: warning: could not fetch the DICOM samples; their checks will be skipped" >&2
fi
