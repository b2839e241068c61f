#!/usr/bin/env bash
# run-kil.sh --build DIR [--source DIR] [--cache DIR]: the kernel-in-the-loop tier (amd64).
# Boots Debian's stock kernel under qemu-system-x86_64 (software emulation, no KVM needed) from
# an initramfs holding easecamd, easecam and board/gadget/easecam-gadget of build DIR, a rendered
# gesture and the helpers (cp2112sim, vidfeed), and runs tests/kernel/init.sh there; then judges
# the take the guest pulled over USB against the offline analysis (easecam_kil_check). The
# kernel package is found through Debian's linux-image-amd64 metapackage (ABI names change) and
# cached. Closing line: "kil: N passed, N failed" over the guest's and the host's RESULT lines.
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
synth=$build/tests/easecam_synth check=$build/tests/easecam_kil_check
for prog in "$easecamd" "$easecam" "$synth" "$check"; do
    [ -x "$prog" ] || skip "$prog not built"
done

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
t0=$(date +%s)
# The recording fed through vivid: a rendered ease-in-out with sensor noise (every frame is
# distinct, so each stored frame names the recorded frame it is).
"$synth" -o "$work/gesture.y4m" --truth "$work/truth.json" --size 160x120 --fps 30 --ease inout \
    --frames 20,45,20 --start-x 50 --start-y 60 --noise 1 --seed 5 > /dev/null
gcc -static -O2 -o "$work/cp2112sim" "$here/cp2112sim.c"
gcc -static -O2 -o "$work/vidfeed" "$here/vidfeed.c"
cp "$src/board/gadget/easecam-gadget" "$work/easecam-gadget"
"$here/mkinitramfs.sh" "$kroot" "$kver" "$here/init.sh" "$work/initrd.gz" \
    "dummy_hcd libcomposite usb_f_acm cdc_acm configfs vivid uhid hid_cp2112 virtio_pci virtio_blk" \
    "$easecamd" "$easecam" "$work/easecam-gadget" "$work/cp2112sim" "$work/vidfeed" "$work/gesture.y4m"
truncate -s 64M "$work/out.img"   # the guest writes the pulled library here, as a tar
echo "kernel-in-the-loop: booting $kver (qemu-system-x86_64, TCG)"
# Console lines live (kernel messages left out), and whole in console.log.
timeout 600 qemu-system-x86_64 -nographic -no-reboot -nic none -bios /usr/share/qemu/qboot.rom \
    -accel tcg -m 1024 -smp 2 -kernel "$vmlinux" -initrd "$work/initrd.gz" \
    -drive "file=$work/out.img,format=raw,if=virtio" \
    -append "console=ttyS0 quiet panic=-1 ${EASECAM_KIL_APPEND:-}" < /dev/null |
    sed -u 's/\r$//' | tee "$work/console.log" | grep --line-buffered -vE '^\[ *[0-9.]+\] ' || true
t_vm=$(date +%s)
grep -qE '^kil guest: [0-9]+ passed, [0-9]+ failed$' "$work/console.log" || echo "RESULT FAIL the guest did not finish (no closing line)" | tee -a "$work/console.log"

# Host half: the pulled take against the offline analysis, with the host's own easecam.
take=$work/out/library/takes/take-000001
mkdir -p "$work/out"
tar -x -f "$work/out.img" -C "$work/out" 2> /dev/null || true
if [ -f "$take/analysis.json" ] && [ -f "$take/frames.y4m" ]; then
    if ! { "$easecam" extract --json --marker 50,60 -o "$work/offline-take.json" "$take/frames.y4m" &&
        "$easecam" extract --json --marker 50,60 -o "$work/offline-recording.json" "$work/gesture.y4m" &&
        "$easecam" compare --json "$take" "$work/offline-recording.json" > "$work/compare.json"; }; then
        echo "RESULT FAIL easecam extract/compare on the host" | tee -a "$work/console.log"
    fi
    # Tolerances (docs/board.md): the device's analysis equals the offline one on the take's own
    # frames exactly (the same integer code on the same bytes); the recording reaches the camera
    # byte-exact, and the lockstep feed misses none of its frames (--max-skips 0); against the
    # recording's own curve only the frames held at either end differ: r >= 0.99 (measured
    # 1.00000). Both analyses start the marker where the hand starts (analysis.marker in init.sh):
    # the automatic search made easecamd cheap during the rest, faster than the loop, which then
    # showed frames twice.
    "$check" --take "$take" --offline "$work/offline-take.json" --recording "$work/gesture.y4m" \
        --compare "$work/compare.json" --truth "$work/truth.json" --min-r 0.99 --max-skips 0 | tee -a "$work/console.log" || true
else
    echo "RESULT FAIL no pulled take came out of the guest" | tee -a "$work/console.log"
fi
passed=$(grep -c '^RESULT PASS' "$work/console.log" || true)
failed=$(grep -c '^RESULT FAIL' "$work/console.log" || true)
t1=$(date +%s)
echo "kernel-in-the-loop: $((t1 - t0)) s (VM $((t_vm - t0)) s, host checks $((t1 - t_vm)) s)"
echo "kil: $passed passed, $failed failed"
[ "$failed" -eq 0 ] && [ "$passed" -gt 0 ]
