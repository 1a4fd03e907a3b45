#!/usr/bin/env bash
# Installs the Debian 12 packages valvesim needs (../shared/reference/dependencies.md).
# A no-op when every package is present; runs `apt-get update` only when something is
# missing; uses sudo when not run as root.
#
#   bash cmake/install-deps.sh           install what is missing
#   bash cmake/install-deps.sh --check   list what is missing, install nothing (exit 1 if any)
set -euo pipefail

packages=(
  # build tools
  cmake g++ make pkg-config ccache
  # the fuzz targets (fuzz/README.md): clang with libFuzzer and the sanitizer runtimes
  clang libclang-rt-14-dev
  # libraries the code uses today
  libeigen3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev libcli11-dev nlohmann-json3-dev
  libopenmpi-dev openmpi-bin libhdf5-openmpi-dev libvtk9-dev libsuitesparse-dev
  libgmsh-dev gmsh libmuparser-dev libgtest-dev
  # optimised single-threaded BLAS for CHOLMOD/UMFPACK (about 3x faster factorisations than
  # the reference BLAS; selected automatically through Debian's alternatives)
  libopenblas0-serial
  # needed by the planned stages (preprocess: CGAL; fluid solver: PETSc, hypre); cheap to
  # install now. petsc-dev prints "update-alternatives: error: no alternatives for petsc"
  # while installing; that message is harmless (the install succeeds).
  libcgal-dev petsc-dev libhypre-dev
  # Boost.Math (header-only) for the cohort statistics; also a dependency of libcgal-dev
  libboost-dev
  # h5diff, which the determinism test uses to compare HDF5 files by their values
  hdf5-tools
  # an X server for VTK's off-screen rendering of the report's leaflet images (Debian's VTK
  # has no OSMesa/EGL; the report runs the renderer under xvfb-run when there is no display)
  xvfb xauth
)

check_only=false
case "${1:-}" in
  --check) check_only=true ;;
  "") ;;
  -h | --help)
    sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'
    exit 0
    ;;
  *)
    echo "install-deps.sh: unknown option '$1' (use --check or no option)" >&2
    exit 2
    ;;
esac

if ! command -v dpkg >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
  echo "install-deps.sh: this script needs Debian's dpkg and apt-get (valvesim targets Debian 12)." >&2
  echo "On another system install the equivalents of: ${packages[*]}" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg -s "$p" 2>/dev/null | grep -q '^Status: install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all dependencies present (${#packages[@]} packages)"
  exit 0
fi

echo "install-deps.sh: missing ${#missing[@]} package(s): ${missing[*]}"
if $check_only; then
  exit 1
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null 2>&1; then
    echo "install-deps.sh: not running as root and sudo is not installed." >&2
    echo "Run as root:  apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  as_root=(sudo)
fi

export DEBIAN_FRONTEND=noninteractive
if ! "${as_root[@]}" apt-get update; then
  echo "install-deps.sh: 'apt-get update' failed (network or apt sources?); nothing was installed." >&2
  exit 1
fi
if ! "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y "${missing[@]}"; then
  echo "install-deps.sh: 'apt-get install' failed for: ${missing[*]}" >&2
  echo "Fix the apt error above, then run  bash cmake/install-deps.sh  again." >&2
  exit 1
fi
echo "install-deps.sh: installed ${missing[*]}"
