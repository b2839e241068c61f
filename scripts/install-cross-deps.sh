#!/usr/bin/env bash
# Installs what the aarch64 cross-build (preset `aarch64`) needs on a Debian 12 amd64 host:
# the arm64 -dev packages from Debian's multiarch archive, beside the amd64 ones, and qemu-user
# so that ctest runs the aarch64 unit tests. Called by scripts/install-deps.sh --with-cross.
# A package that is not co-installable with the amd64 system (apt would remove something to
# install it) is left out with a loud message; the build then leaves out the part that needs it.
# Safe to run again: packages already present are skipped.
set -euo pipefail

host=(g++-aarch64-linux-gnu binutils-aarch64-linux-gnu qemu-user
      libeigen3-dev nlohmann-json3-dev libcli11-dev)        # arch-independent headers serve both
arm64=(libcpputest-dev libfmt-dev libgpiod-dev libcamera-dev libsystemd-dev libinih-dev zlib1g-dev
       libhwy-dev)  # Highway: headers are shared, but its dispatch library is per architecture

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
apt_get() { $SUDO apt-get -o DPkg::Lock::Timeout=600 "$@"; }
installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }

if ! dpkg --print-foreign-architectures | grep -qx arm64; then
  echo "install-cross-deps: adding the arm64 architecture to dpkg"
  $SUDO dpkg --add-architecture arm64
fi
want=("${host[@]}")
for p in "${arm64[@]}"; do want+=("$p:arm64"); done
missing=()
for p in "${want[@]}"; do installed "$p" || missing+=("$p"); done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-cross-deps: all ${#want[@]} packages present"
  exit 0
fi
# The arm64 package lists exist only after an update that followed --add-architecture.
apt_get update -qq

# Multiarch co-installability: an :arm64 package must install without removing anything
# (Multi-Arch: same packages need the same version on both architectures; apt upgrades the
# amd64 twin to match, which is fine, but a removal is not).
ok=()
for p in "${missing[@]}"; do
  sim=$(apt-get -s install --no-install-recommends "$p" 2>&1) || {
    echo "install-cross-deps: WARNING: $p cannot be installed here; left out:" >&2
    echo "$sim" | grep -E '^(E:| )' | head -5 >&2
    continue
  }
  if echo "$sim" | grep -q '^Remv'; then
    echo "install-cross-deps: WARNING: $p is not co-installable with the amd64 system" \
         "(apt would remove: $(echo "$sim" | awk '/^Remv/{print $2}' | tr '\n' ' ')); left out" >&2
    continue
  fi
  ok+=("$p")
done
[ ${#ok[@]} -gt 0 ] || { echo "install-cross-deps: nothing installable" >&2; exit 1; }
echo "install-cross-deps: installing ${ok[*]}"
apt_get install -y -qq --no-install-recommends "${ok[@]}" >/dev/null
echo "install-cross-deps: done"
