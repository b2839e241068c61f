#!/usr/bin/env bash
# Builds the host package, easecam_<version>_<arch>.deb (stripped easecam, a man page per
# command, bash and zsh completion, docs; docs/packaging.md), checks what it holds and, with
# --install-test, installs it with apt into a clean Debian 12 chroot and runs it there.
#   scripts/package-host.sh [--build DIR] [--install-test]
#   --build DIR       the build to package (default build-release: configured as CI's Release
#                     build if it does not exist yet; an existing one is used as it is)
#   --install-test    apt install ./easecam_*.deb in a chroot made by mmdebstrap (its tarball is
#                     cached in ${XDG_CACHE_HOME:-~/.cache}/easecam/chroot), then easecam --help,
#                     man -w easecam-extract, the completion files, and apt remove
# The packages land in DIR/packages. Needs root for the chroot; help2man and mmdebstrap come
# from scripts/install-deps.sh --with-package.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-release install_test=0
while [ $# -gt 0 ]; do
    case "$1" in
        --build) [ $# -ge 2 ] || { echo "package-host: --build needs a folder" >&2; exit 2; }; build=$2; shift 2 ;;
        --install-test) install_test=1; shift ;;
        -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
        *) echo "package-host: unknown option '$1' (see --help)" >&2; exit 2 ;;
    esac
done
say() { echo "package-host: $*"; }
die() { echo "package-host: $*" >&2; exit 1; }
command -v help2man >/dev/null || die "help2man missing: run scripts/install-deps.sh --with-package"

if [ ! -f "$build/CMakeCache.txt" ]; then
    # The same configuration as CI's Release build (.ci/run), so CI's build is shared.
    cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DEASECAM_WERROR=ON -DEASECAM_BUILD_TESTS=OFF >/dev/null
else
    cmake -S . -B "$build" >/dev/null  # finds help2man if it came after the build was configured
fi
cmake --build "$build" -j"$(nproc)" --target easecam easecam_package_files easecam_blender_addon

# Only the host component: a Release build of the whole tree also configures the board package.
pkgdir=$build/packages
rm -f "$pkgdir"/easecam_*.deb "$pkgdir"/easecam-dbgsym_*.ddeb
(cd "$build" && cpack -G DEB -D CPACK_COMPONENTS_ALL=host -B "$(pwd)/packages" >/dev/null) || die "cpack failed (see $build/packages/_CPack_Packages)"
debs=("$pkgdir"/easecam_*.deb)
if [ ! -f "${debs[0]}" ] || [ ${#debs[@]} -ne 1 ]; then die "expected one easecam_*.deb in $pkgdir, found: ${debs[*]}"; fi
deb=${debs[0]}

# What the package holds, and that the binary in it is stripped.
listing=$(dpkg-deb -c "$deb" | awk '{print $6}')
missing=()
for f in ./usr/bin/easecam ./usr/share/man/man1/easecam.1.gz ./usr/share/man/man1/easecam-extract.1.gz \
         ./usr/share/bash-completion/completions/easecam ./usr/share/zsh/vendor-completions/_easecam \
         ./usr/share/doc/easecam/README.md ./usr/share/doc/easecam/docs/cli.md ./usr/share/doc/easecam/docs/serve.png ./usr/lib/udev/rules.d/70-easecam.rules \
         ./usr/share/easecam/blender/easecam_blender_addon.zip; do
    grep -qx "$f" <<< "$listing" || missing+=("$f")
done
[ ${#missing[@]} -eq 0 ] || die "$deb lacks ${missing[*]}"
scratch=$(mktemp -d "${TMPDIR:-/tmp}/easecam-package.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
dpkg-deb -x "$deb" "$scratch/deb"
if readelf -S "$scratch/deb/usr/bin/easecam" | grep -qE '\.debug_info|\.symtab'; then
    die "usr/bin/easecam in $deb is not stripped"
fi
built=$(stat -c %s "$build/host_tool/easecam") shipped=$(stat -c %s "$scratch/deb/usr/bin/easecam")
say "$(basename "$deb"): $(stat -c %s "$deb") bytes; easecam $shipped bytes stripped ($built as built);" \
    "$(grep -c '/man1/.*\.1\.gz$' <<< "$listing") man pages"
say "Depends: $(dpkg-deb -f "$deb" Depends)"
for ddeb in "$pkgdir"/easecam-dbgsym_*.ddeb; do
    [ -f "$ddeb" ] && say "$(basename "$ddeb"): $(stat -c %s "$ddeb") bytes (debug info, by build id)"
done

[ "$install_test" -eq 1 ] || exit 0

# --- install test in a clean chroot ---
[ "$(id -u)" -eq 0 ] || die "--install-test needs root (chroot)"
command -v mmdebstrap >/dev/null || die "mmdebstrap missing: run scripts/install-deps.sh --with-package"
cache=${XDG_CACHE_HOME:-$HOME/.cache}/easecam/chroot
base=$cache/bookworm-apt.tar
mkdir -p "$cache/archives/partial"
start=$(date +%s)
if [ ! -f "$base" ]; then
    # Debian 12 with apt and man-db only; made once, then reused (delete it to refresh).
    say "making the chroot tarball $base (mmdebstrap)"
    mmdebstrap --quiet --variant=apt --include=man-db bookworm "$base.part" || die "mmdebstrap failed"
    mv "$base.part" "$base"
fi
root=$scratch/root
mkdir -p "$root"
tar -C "$root" -xf "$base"
cp "$deb" "$root/tmp/"
cp /etc/resolv.conf "$root/etc/resolv.conf"
# A private mount namespace: /proc, /dev and the cached .debs unmount themselves on exit.
# shellcheck disable=SC2016  # expanded by the inner shell
unshare --mount --fork bash -euo pipefail -c '
    root=$1 cache=$2 deb=/tmp/$3
    mount -t proc proc "$root/proc"
    mount --rbind /dev "$root/dev"
    mount --bind "$cache/archives" "$root/var/cache/apt/archives"
    inroot() { chroot "$root" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root LANG=C.UTF-8 "$@"; }
    inroot apt-get update -qq
    inroot apt-get install -y -qq --no-install-recommends "$deb" >/dev/null
    echo "install-test: installed $(inroot dpkg-query -W -f="\${Package} \${Version}" easecam)"
    inroot easecam --help | grep -q "^Usage: easecam"
    inroot easecam --version
    echo "install-test: man -w easecam-extract: $(inroot man -w easecam-extract)"
    inroot test -f /usr/share/zsh/vendor-completions/_easecam
    inroot bash -c "source /usr/share/bash-completion/completions/easecam && complete -p easecam"
    inroot apt-get remove -y -qq easecam >/dev/null
    if inroot test -e /usr/bin/easecam; then echo "install-test: apt remove left /usr/bin/easecam" >&2; exit 1; fi
    echo "install-test: removed cleanly"
' bash "$root" "$cache" "$(basename "$deb")" || die "install test failed"
say "install test passed in a clean Debian 12 chroot ($(($(date +%s) - start)) s)"
