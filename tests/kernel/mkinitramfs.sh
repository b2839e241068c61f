#!/usr/bin/env bash
# mkinitramfs.sh KROOT KVER INIT OUT.cpio.gz "MODULES" [FILE...]
# A busybox-static initramfs for the kernel-in-the-loop tier: the module closure of MODULES
# (modprobe --show-depends against KROOT, an unpacked Debian linux-image package), INIT as
# /init, and each FILE in /bin (a dynamically linked program brings the libraries ldd names).
set -euo pipefail
kroot=$(realpath "$1") kver=$2 init=$3 out=$4 mods=$5
shift 5
busybox=${BUSYBOX:-/bin/busybox}
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
mkdir -p "$root"/{bin,sbin,proc,sys,dev,tmp,run,etc,lib/modules/"$kver"}
cp "$busybox" "$root/bin/busybox"
for applet in $("$busybox" --list); do
    [ -e "$root/bin/$applet" ] || ln -s busybox "$root/bin/$applet"
done
[ -f "$kroot/lib/modules/$kver/modules.dep" ] || depmod -b "$kroot" "$kver"
for m in $mods; do
    modprobe -d "$kroot" -S "$kver" --show-depends "$m" | awk '$1 == "insmod" { print $2 }'
done | sort -u | while read -r ko; do
    rel=${ko#"$kroot"/}
    mkdir -p "$root/$(dirname "$rel")"
    cp "$ko" "$root/$rel"
done
cp "$kroot/lib/modules/$kver"/modules.{order,builtin,builtin.modinfo} "$root/lib/modules/$kver/"
depmod -b "$root" "$kver"
# ELF files lose their debug sections: the initramfs is unpacked under emulation, every MB costs.
for f in "$@"; do
    cp -L "$f" "$root/bin/"
    if file -L "$f" | grep -q ELF; then strip --strip-debug "$root/bin/$(basename "$f")"; fi
    if file -L "$f" | grep -q 'dynamically linked'; then
        for lib in $(ldd "$f" | grep -o '/[^ ]*'); do
            mkdir -p "$root$(dirname "$lib")"
            cp -L "$lib" "$root$lib"
            strip --strip-debug "$root$lib" 2> /dev/null || true
        done
    fi
done
install -m 755 "$init" "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet) | gzip -1 > "$out"
echo "initramfs $out: $(du -h "$out" | cut -f1), $(find "$root/lib/modules" -name '*.ko*' | wc -l) modules"
