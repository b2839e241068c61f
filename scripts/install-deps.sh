#!/usr/bin/env bash
# Installs every Debian package easecam needs to build, test and run.
# Usage: scripts/install-deps.sh [--with-interop] [--with-opencv] [--with-cross] [--with-board]
#   default:        compiler, CMake, CppUTest, Eigen, CLI11, nlohmann-json, fmt, aarch64 g++
#   --with-opencv:  Debian's OpenCV (the benchmark's and evaluation's peer)
#   --with-interop: readers that check exported files (Blender, assimp, Node for gltf-validator)
#   --with-cross:   the aarch64 cross-build: arm64 -dev packages (multiarch) and qemu-user
#                   (scripts/install-cross-deps.sh)
#   --with-board:   the board files' checks (systemd-analyze, udevadm, shellcheck, dpkg-shlibdeps)
#   --all:          everything above but --with-cross
# Safe to run again: packages already present are skipped, so a second run costs a second.
set -euo pipefail

base=(build-essential cmake ninja-build pkg-config git
      libcpputest-dev libeigen3-dev libcli11-dev nlohmann-json3-dev libfmt-dev
      g++-aarch64-linux-gnu binutils-aarch64-linux-gnu)
opencv=(libopencv-dev)
interop=(blender assimp-utils nodejs npm)
board=(systemd udev shellcheck dpkg-dev)

want=("${base[@]}")
with_cross=""
for arg in "$@"; do
  case "$arg" in
    --with-opencv) want+=("${opencv[@]}") ;;
    --with-interop) want+=("${interop[@]}") ;;
    --all) want+=("${opencv[@]}" "${interop[@]}" "${board[@]}") ;;
    --with-cross) with_cross=1 ;;
    --with-board) want+=("${board[@]}") ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "install-deps: unknown option '$arg' (see --help)" >&2; exit 2 ;;
  esac
done
[ -z "$with_cross" ] || "$(dirname "$0")/install-cross-deps.sh"

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
