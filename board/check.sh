#!/usr/bin/env bash
# Checks the board files without a board (ctest test board_files, label board):
#   lint            shellcheck on the gadget script, the maintainer scripts, this script
#   systemd         systemd-analyze verify on the units (installed into a scratch root) and the
#                   offline security exposure of easecamd.service
#   sysusers        systemd-sysusers --root on a scratch root creates the user and the gpio group
#   udev            the rules parsed by udevadm (Debian 12's udev has no `udevadm verify`: the
#                   rules go into a private mount of /run/udev/rules.d and `udevadm test` loads them)
#   config          the default configuration accepted by easecamd --check-config
#   gadget          easecam-gadget start on a scratch directory standing in for configfs
#   package         cpack -G DEB, then dpkg-deb -c / -f on each package
# A check whose tool is missing prints "SKIPPED: ..." (scripts/install-deps.sh --with-board
# installs them all). Usage: board/check.sh --source DIR --build DIR [--easecamd PATH]
set -uo pipefail

src="" build="" easecamd=""
while [ $# -gt 0 ]; do
    case "$1" in
        --source) src=$2; shift 2 ;;
        --build) build=$2; shift 2 ;;
        --easecamd) easecamd=$2; shift 2 ;;
        *) echo "check.sh: unknown argument '$1'" >&2; exit 2 ;;
    esac
done
if [ -z "$src" ] || [ -z "$build" ]; then
    echo "usage: check.sh --source DIR --build DIR [--easecamd PATH]" >&2
    exit 2
fi
board=$src/board
scratch=$(mktemp -d "${TMPDIR:-/tmp}/easecam-board-check.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

passed=0 failed=0 skipped=0
pass() { echo "PASS: $1"; passed=$((passed + 1)); }
fail() { echo "FAIL: $1"; failed=$((failed + 1)); }
skip() { echo "SKIPPED: $1"; skipped=$((skipped + 1)); }
have() { command -v "$1" >/dev/null 2>&1; }

# --- shellcheck ---
if have shellcheck; then
    if out=$(shellcheck -s sh "$board/gadget/easecam-gadget" "$board"/debian/* "$src/tests/kernel/init.sh" 2>&1) &&
       out2=$(shellcheck "$board/check.sh" "$src/scripts/install-cross-deps.sh" \
                  "$src/tests/kernel/run-kil.sh" "$src/tests/kernel/mkinitramfs.sh" 2>&1); then
        pass "shellcheck: gadget, maintainer, kernel-tier and check scripts, install-cross-deps.sh"
    else
        echo "$out" "${out2:-}"
        fail "shellcheck"
    fi
else
    skip "shellcheck: shellcheck missing"
fi

# --- systemd units ---
if have systemd-analyze; then
    root=$scratch/root
    mkdir -p "$root/usr/bin" "$root/usr/lib/easecam" "$root/usr/lib/systemd/system" "$root/etc"
    # The units' dependencies (sysinit.target, sys-kernel-config.mount, ...) come from the
    # build host's systemd, copied into the scratch root.
    cp -a /lib/systemd/system/. "$root/usr/lib/systemd/system/"
    cp "$board"/systemd/*.service "$root/usr/lib/systemd/system/"
    # verify wants the ExecStart programs to exist; stand-ins do, where the real ones are not built.
    if [ -n "$easecamd" ] && [ -x "$easecamd" ]; then cp "$easecamd" "$root/usr/bin/easecamd"
    else printf '#!/bin/sh\n' > "$root/usr/bin/easecamd"; chmod +x "$root/usr/bin/easecamd"; fi
    cp "$board/gadget/easecam-gadget" "$root/usr/lib/easecam/"
    out=$(cd "$root/usr/lib/systemd/system" &&
          SYSTEMD_LOG_LEVEL=notice systemd-analyze verify --man=no --root="$root" \
              easecamd.service easecam-gadget.service 2>&1)
    rc=$?
    # Offline, outside a booted system, verify cannot see the rest of the unit graph: the lines
    # naming units of the host system (not ours) are not about our files.
    ours=$(echo "$out" | grep -E 'easecam' | grep -vE 'Failed to (prepare filename|load unit)' || true)
    if [ $rc -eq 0 ] && [ -z "$ours" ]; then
        pass "systemd-analyze verify: easecamd.service, easecam-gadget.service"
    else
        echo "$out"
        fail "systemd-analyze verify"
    fi
    if sec=$(systemd-analyze security --offline=yes --root="$root" \
                 "$root/usr/lib/systemd/system/easecamd.service" 2>&1); then
        level=$(echo "$sec" | grep -E 'Overall exposure level' | sed 's/.*: //')
        echo "easecamd.service exposure (systemd-analyze security --offline): $level"
        score=$(echo "$level" | grep -oE '^[0-9.]+')
        if [ -n "$score" ] && awk -v s="$score" 'BEGIN { exit !(s <= 3.0) }'; then
            pass "systemd-analyze security: easecamd.service exposure $score <= 3.0"
        else
            echo "$sec" | grep -E '✗' | head -20
            fail "systemd-analyze security: exposure '$level' above 3.0"
        fi
    else
        echo "$sec" | tail -5
        skip "systemd-analyze security --offline not supported here"
    fi
else
    skip "systemd units: systemd-analyze missing (package systemd)"
fi

# --- sysusers ---
if have systemd-sysusers; then
    mkdir -p "$scratch/sysroot/etc"
    if out=$(systemd-sysusers --root="$scratch/sysroot" "$board/sysusers/easecam.conf" 2>&1) &&
       grep -q '^easecam:x:[0-9]*:[0-9]*:.*:/var/lib/easecam:/usr/sbin/nologin$' "$scratch/sysroot/etc/passwd" &&
       grep -q '^gpio:' "$scratch/sysroot/etc/group"; then
        pass "systemd-sysusers: user easecam (no login, home /var/lib/easecam) and group gpio"
    else
        echo "$out"
        fail "systemd-sysusers board/sysusers/easecam.conf"
    fi
else
    skip "sysusers: systemd-sysusers missing (package systemd)"
fi

# --- udev rules ---
if have udevadm && have unshare; then
    # shellcheck disable=SC2016  # expanded by the inner shell
    out=$(unshare -m sh -c '
        mkdir -p /run/udev/rules.d && mount -t tmpfs easecam-check /run/udev/rules.d &&
        cp "$1"/udev/*.rules /run/udev/rules.d/ &&
        udevadm test --action=add /sys/class/tty/ptmx 2>&1' sh "$board" 2>&1)
    rc=$?
    if [ $rc -ne 0 ] && ! echo "$out" | grep -q 'Reading rules file: /run/udev/rules.d/70-easecam.rules'; then
        echo "$out" | tail -5
        skip "udev rules: could not load them in a private mount namespace (rc $rc)"
    else
        # "Unknown group" is expected where the board's groups do not exist (the build host).
        bad=$(echo "$out" | grep -E '^/run/udev/rules.d/[0-9]+-easecam[^:]*:[0-9]+ ' | grep -v 'Unknown group' || true)
        n=$(echo "$out" | grep -c 'Reading rules file: /run/udev/rules.d/[0-9]*-easecam' || true)
        if [ -z "$bad" ] && [ "$n" -eq 2 ]; then
            pass "udev rules parse cleanly (udevadm test): 60-easecam-board.rules, 70-easecam.rules"
        else
            echo "$bad"
            fail "udev rules ($n of 2 read)"
        fi
    fi
else
    skip "udev rules: udevadm missing (package udev)"
fi

# --- default configuration ---
if [ -n "$easecamd" ] && [ -x "$easecamd" ]; then
    if out=$("$easecamd" --check-config --config "$board/config/easecamd.conf" 2>&1) &&
       echo "$out" | grep -q '"button.line": "17"' && echo "$out" | grep -q '"link.device": "/dev/ttyGS0"'; then
        pass "board/config/easecamd.conf accepted by easecamd --check-config"
    else
        echo "$out" | head -20
        fail "board/config/easecamd.conf refused by easecamd --check-config"
    fi
else
    skip "default configuration: easecamd not built"
fi

# --- gadget script on a stand-in configfs ---
cfs=$scratch/configfs
mkdir -p "$cfs/usb_gadget"
if out=$(EASECAM_CONFIGFS=$cfs EASECAM_USB_UDC=dummy_udc.0 EASECAM_USB_SERIAL=0000cafe \
         sh "$board/gadget/easecam-gadget" start 2>&1); then
    g=$cfs/usb_gadget/easecam
    got="$(cat "$g/idVendor"):$(cat "$g/idProduct") $(cat "$g/strings/0x409/product") $(cat "$g/strings/0x409/serialnumber") $(cat "$g/UDC") $(readlink "$g/configs/c.1/acm.usb0")"
    want="0x1d6b:0x0104 easecam 0000cafe dummy_udc.0 $g/functions/acm.usb0"
    if [ "$got" = "$want" ] && [ "$(cat "$g/bDeviceClass")" = 0xEF ]; then
        pass "easecam-gadget start: ids, strings, ACM function linked into c.1, bound to the UDC"
    else
        echo "got:  $got"; echo "want: $want"
        fail "easecam-gadget start wrote the wrong gadget"
    fi
else
    echo "$out"
    fail "easecam-gadget start"
fi
if EASECAM_CONFIGFS=$scratch/none sh "$board/gadget/easecam-gadget" start 2>"$scratch/err"; then
    fail "easecam-gadget start without configfs should fail"
elif grep -q 'usb_gadget missing' "$scratch/err"; then
    pass "easecam-gadget start without configfs fails with a message"
else
    cat "$scratch/err"; fail "easecam-gadget: unclear message without configfs"
fi

# --- packages ---
if have cpack && have dpkg-deb && [ -f "$build/CPackConfig.cmake" ]; then
    if out=$(cpack --config "$build/CPackConfig.cmake" -B "$scratch/pkg" 2>&1); then
        ok=1
        for deb in "$scratch"/pkg/*.deb; do
            name=$(dpkg-deb -f "$deb" Package)
            echo "== $(basename "$deb"): Depends: $(dpkg-deb -f "$deb" Depends)"
            dpkg-deb -c "$deb" | awk '{print "   " $1, $6}'
            case "$name" in
                easecamd) need="./usr/bin/easecamd ./usr/lib/systemd/system/easecamd.service ./usr/lib/systemd/system/easecam-gadget.service ./usr/lib/easecam/easecam-gadget ./usr/lib/sysusers.d/easecam.conf ./usr/lib/udev/rules.d/60-easecam-board.rules ./etc/easecam/easecamd.conf ./etc/default/easecam-gadget" ;;
                easecam) need="./usr/bin/easecam ./usr/lib/udev/rules.d/70-easecam.rules" ;;
                *) need="" ;;
            esac
            for f in $need; do
                dpkg-deb -c "$deb" | awk '{print $6}' | grep -qx "$f" || { echo "missing in $name: $f"; ok=0; }
            done
        done
        debs=$(cd "$scratch/pkg" && echo ./*.deb)
        if [ $ok -eq 1 ]; then pass "cpack -G DEB: $debs"
        else fail "cpack packages lack files"; fi
    else
        echo "$out" | tail -20
        fail "cpack"
    fi
else
    skip "packages: cpack, dpkg-deb or $build/CPackConfig.cmake missing"
fi

echo "board: $passed passed, $failed failed, $skipped skipped"
[ $failed -eq 0 ]
