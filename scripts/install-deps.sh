#!/usr/bin/env bash
# Installs grainpack's build and test dependencies from Debian 12 packages.
# Idempotent: prints nothing and exits 0 when everything is already installed.
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev            # linear algebra, used in every public header
  libcgal-dev              # exact predicates: mesh convexity, Laguerre/Voronoi cells
  libccd-dev libfcl-dev    # narrow-phase cross-checks (GJK/EPA/MPR, FCL meshes)
  libopenvdb-dev libtbb-dev libboost-iostreams-dev   # voxel fields (.vdb); FindOpenVDB needs boost iostreams
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev
  voro++-dev               # independent cross-check of the radical tessellation in tests
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
