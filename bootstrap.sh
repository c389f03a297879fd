#!/usr/bin/env bash
# Installs, from Debian 12 packages, whatever cellproj needs that is missing
# (./bootstrap.sh --peers: and what tools/vtk_peer.py needs).
# Idempotent and quiet when everything is present. Needs root (or sudo) only
# when something must be installed.
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config ccache
  libgtest-dev libgmock-dev libbenchmark-dev
  libglm-dev libtomlplusplus-dev libpugixml-dev zlib1g-dev nlohmann-json3-dev
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev
  libopenexr-dev libpng-dev
  libexodusii-dev libsilo-dev libimgui-dev libstb-dev
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools
  libglfw3-dev xvfb xauth x11-apps xdotool
  chromium python3-matplotlib
)
# --peers: also VTK's Python bindings, for tools/vtk_peer.py (the peer
# renderers that measurements compare against; the tests do not need them).
[ "${1:-}" = "--peers" ] && packages+=(python3-vtk9)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "bootstrap: installing ${missing[*]}" >&2
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
