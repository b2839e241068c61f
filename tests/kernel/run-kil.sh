#!/usr/bin/env bash
# run-kil.sh --build DIR [--source DIR] [--cache DIR]: the kernel-in-the-loop tier (amd64).
# Boots Debian's stock kernel under qemu-system-x86_64 (software emulation, no KVM needed) from
# an initramfs holding easecamd, easecam and board/gadget/easecam-gadget of build DIR, and runs
# tests/kernel/init.sh there. The kernel package is found through Debian's linux-image-amd64
# metapackage (ABI names change) and cached. Prints the guest's "kil: N passed, N failed".
# Without qemu-system-x86_64 or the programs it prints "SKIPPED: ..." and exits 0.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd) build="" cache=${XDG_CACHE_HOME:-$HOME/.cache}/easecam/kernel
while [ $# -gt 0 ]; do
    case "$1" in
        --build) build=$2; shift 2 ;;
        --source) src=$2; shift 2 ;;
        --cache) cache=$2; shift 2 ;;
        *) echo "run-kil.sh: unknown argument '$1'" >&2; exit 2 ;;
    esac
done
[ -n "$build" ] || { echo "usage: run-kil.sh --build DIR [--source DIR] [--cache DIR]" >&2; exit 2; }
skip() { echo "SKIPPED: kernel-in-the-loop: $*"; exit 0; }
for tool in qemu-system-x86_64 busybox cpio depmod modprobe gcc; do
    command -v "$tool" > /dev/null || skip "$tool missing (scripts/install-deps.sh --with-kernel)"
done
[ -e /usr/share/qemu/qboot.rom ] || skip "/usr/share/qemu/qboot.rom missing (qemu-system-x86)"
easecamd=$build/firmware/easecamd easecam=$build/host_tool/easecam
if [ ! -x "$easecamd" ] || [ ! -x "$easecam" ]; then skip "easecamd or easecam not built in $build"; fi

# The kernel: the package linux-image-amd64 depends on, downloaded once into the cache.
mkdir -p "$cache"
pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/.*Depends: \(linux-image-[0-9][^ ]*\)/\1/p' | head -n 1)
[ -n "$pkg" ] || skip "apt-cache knows no linux-image-amd64 (apt-get update first)"
kver=${pkg#linux-image-}
kroot=$cache/$kver
if [ ! -f "$kroot/boot/vmlinuz-$kver" ]; then
    echo "kernel-in-the-loop: fetching $pkg"
    (cd "$cache" && apt-get download "$pkg" > /dev/null 2>&1) || skip "apt-get download $pkg failed"
    rm -rf "$kroot.tmp" && dpkg-deb -x "$cache/${pkg}"_*.deb "$kroot.tmp" && mv "$kroot.tmp" "$kroot"
    rm -f "$cache/${pkg}"_*.deb
fi
# PVH boot of the decompressed ELF skips the firmware and xz stages (about 3 s under TCG).
vmlinux=$kroot/vmlinux
if [ ! -s "$vmlinux" ]; then
    z=$kroot/boot/vmlinuz-$kver
    off=$(LC_ALL=C grep -obUa $'\xfd7zXZ' "$z" | head -n 1 | cut -d: -f1)
    tail -c +$((off + 1)) "$z" | xz -dc 2> /dev/null > "$vmlinux" || true
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/easecam-kil.XXXXXX")
trap 'rm -rf "$work"' EXIT
gcc -static -O2 -o "$work/cp2112sim" "$here/cp2112sim.c"
cp "$src/board/gadget/easecam-gadget" "$work/easecam-gadget"
"$here/mkinitramfs.sh" "$kroot" "$kver" "$here/init.sh" "$work/initrd.gz" \
    "dummy_hcd libcomposite usb_f_acm cdc_acm configfs vivid uhid hid_cp2112" \
    "$easecamd" "$easecam" "$work/easecam-gadget" "$work/cp2112sim"
echo "kernel-in-the-loop: booting $kver (qemu-system-x86_64, TCG)"
timeout 600 qemu-system-x86_64 -nographic -no-reboot -nic none -bios /usr/share/qemu/qboot.rom \
    -accel tcg -m 1024 -smp 2 -kernel "$vmlinux" -initrd "$work/initrd.gz" \
    -append "console=ttyS0 quiet panic=-1 ${EASECAM_KIL_APPEND:-}" < /dev/null |
    tr -d '\r' | tee "$work/console.log" | grep -vE '^\[ *[0-9.]+\] ' || true
grep -qE '^kil: [0-9]+ passed, 0 failed$' "$work/console.log" || {
    echo "kernel-in-the-loop: FAILED (no clean closing line)"; exit 1; }
