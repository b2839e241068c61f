#!/usr/bin/env bash
# Installs every Debian package easecam needs to build, test and run.
# Usage: scripts/install-deps.sh [--with-interop] [--with-opencv] [--with-eval] [--with-cross]
#        [--with-board] [--with-kernel] [--with-fuzz] [--with-package]
#   default:        compiler, CMake, CppUTest, Eigen, CLI11, nlohmann-json, fmt, tinygltf, cairo,
#                   aarch64 g++, zlib, libserialport and FFmpeg's libavformat/libavcodec/
#                   libavutil/libswscale (host tool: extract reads MP4/MOV/MKV) with the ffmpeg
#                   CLI (its test encodes clips with it), the firmware's hardware
#                   libraries (libinih, libgpiod, libcamera, libsystemd), Google Highway (the
#                   SIMD layer; the purity test compiles samples with it) and valgrind
#                   (callgrind counts instructions: scripts/count-instructions.sh), cpp-httplib
#                   (easecam serve's web server)
#   --with-opencv:  Debian's OpenCV (the benchmark's and evaluation's peer)
#   --with-eval:    ffmpeg (decodes the evaluation's videos and images; its ctest subset needs it)
#   --with-interop: readers that check exported files (Blender + numpy for its glTF importer,
#                   assimp, Node + the npm gltf-validator and three.js under ~/.cache/easecam/npm)
#                   and Chromium (headless, drives easecam serve's page)
#   --with-cross:   the aarch64 cross-build: arm64 -dev packages (multiarch) and qemu-user
#                   (scripts/install-cross-deps.sh; qemu-user also counts aarch64 instructions)
#   --with-board:   the board files' checks (systemd-analyze, udevadm, shellcheck, dpkg-shlibdeps)
#   --with-kernel:  the kernel-in-the-loop tier (qemu-system-x86, busybox-static, kmod, cpio)
#   --with-fuzz:    clang and libFuzzer with its sanitizer runtimes (scripts/fuzz.sh)
#   --with-package: the host package (scripts/package-host.sh): help2man (man pages at build
#                   time), mmdebstrap (its install test's clean chroot), zsh (the completion test)
#   --all:          everything above but --with-cross and --with-kernel
# Safe to run again: packages already present are skipped, so a second run costs a second.
set -euo pipefail

base=(build-essential cmake ninja-build pkg-config git
      libcpputest-dev libeigen3-dev libcli11-dev nlohmann-json3-dev libfmt-dev libserialport-dev
      libtinygltf-dev libcairo2-dev fonts-dejavu-core
      libavformat-dev libavcodec-dev libavutil-dev libswscale-dev ffmpeg
      g++-aarch64-linux-gnu binutils-aarch64-linux-gnu
      zlib1g-dev libinih-dev libgpiod-dev libcamera-dev libsystemd-dev
      libhwy-dev valgrind libcpp-httplib-dev)
opencv=(libopencv-dev)
eval_tools=(ffmpeg)
interop=(blender python3-numpy assimp-utils nodejs npm chromium)
board=(systemd udev shellcheck dpkg-dev)
kernel=(qemu-system-x86 busybox-static kmod cpio xz-utils file)
fuzz=(clang libclang-rt-14-dev)  # libclang-rt holds libFuzzer (-fsanitize=fuzzer)
package=(help2man mmdebstrap zsh dpkg-dev)

want=("${base[@]}")
with_cross=""
for arg in "$@"; do
  case "$arg" in
    --with-opencv) want+=("${opencv[@]}") ;;
    --with-interop) want+=("${interop[@]}") ;;
    --with-eval) want+=("${eval_tools[@]}") ;;
    --all) want+=("${opencv[@]}" "${interop[@]}" "${eval_tools[@]}" "${board[@]}" "${fuzz[@]}" "${package[@]}") ;;
    --with-cross) with_cross=1 ;;
    --with-board) want+=("${board[@]}") ;;
    --with-kernel) want+=("${kernel[@]}") ;;
    --with-fuzz) want+=("${fuzz[@]}") ;;
    --with-package) want+=("${package[@]}") ;;
    -h|--help) sed -n '2,26p' "$0"; exit 0 ;;
    *) echo "install-deps: unknown option '$arg' (see --help)" >&2; exit 2 ;;
  esac
done
[ -z "$with_cross" ] || "$(dirname "$0")/install-cross-deps.sh"

# The Khronos glTF-Validator and three.js (a glTF reader that plays CUBICSPLINE) come from npm,
# pinned, into a cache folder (never the repo); the interop tests look for them in
# $EASECAM_NPM_PREFIX, else ${XDG_CACHE_HOME:-$HOME/.cache}/easecam/npm.
install_gltf_validator() {
  local prefix="${EASECAM_NPM_PREFIX:-${XDG_CACHE_HOME:-$HOME/.cache}/easecam/npm}"
  local pkg name
  for pkg in gltf-validator@2.0.0-dev.3.10 three@0.187.0; do
    name="${pkg%@*}"
    if [ -f "$prefix/node_modules/$name/package.json" ] &&
       grep -q "\"version\": \"${pkg##*@}\"" "$prefix/node_modules/$name/package.json"; then continue; fi
    echo "install-deps: npm install $pkg into $prefix"
    mkdir -p "$prefix"
    npm install --no-audit --no-fund --silent --prefix "$prefix" "$pkg" >/dev/null
  done
}
with_interop=0
for arg in "$@"; do case "$arg" in --with-interop|--all) with_interop=1 ;; esac; done

missing=()
for p in "${want[@]}"; do
  # Node builds that bundle npm (e.g. NodeSource's nodejs) conflict with Debian's npm package.
  if [ "$p" = npm ] && command -v npm >/dev/null 2>&1; then continue; fi
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#want[@]} packages present"
  [ "$with_interop" -eq 0 ] || install_gltf_validator
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
[ "$with_interop" -eq 0 ] || install_gltf_validator
echo "install-deps: done"
