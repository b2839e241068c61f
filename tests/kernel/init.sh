#!/bin/sh
# /init of the kernel-in-the-loop initramfs: the board's pieces against real kernel drivers.
#   usb:    board/gadget/easecam-gadget on configfs + dummy_hcd; the host side (cdc_acm)
#           enumerates it with the ids, strings and serial the host udev rule matches, and bytes
#           cross /dev/ttyACM0 -> /dev/ttyGS0
#   take:   easecamd with its V4L2 camera on vivid, its libgpiod button on the real hid-cp2112
#           driver (a CP2112 emulated through /dev/uhid), its LED on a second CP2112 line and its
#           link on /dev/ttyGS0: two presses record a take, which is stored and verifies
# Closing line: "kil: N passed, N failed".
export PATH=/bin:/sbin
mount -t proc proc /proc; mount -t sysfs sysfs /sys; mount -t devtmpfs devtmpfs /dev
mount -t tmpfs tmpfs /tmp; mount -t tmpfs tmpfs /run; mkdir -p /dev/shm; mount -t tmpfs tmpfs /dev/shm
echo 0123456789abcdef0123456789abcdef > /etc/machine-id
up() { cut -d' ' -f1 /proc/uptime; }
echo "T_INIT $(up)"
P=0 F=0
ok() { echo "RESULT PASS $1"; P=$((P + 1)); }
bad() { echo "RESULT FAIL $1"; F=$((F + 1)); }
waitfor() { i=0; while [ ! -e "$1" ] && [ $i -lt "${2:-100}" ]; do sleep 0.1; i=$((i + 1)); done; [ -e "$1" ]; }

# ---------------- USB: the board's gadget script on dummy_udc ----------------
modprobe dummy_hcd; modprobe libcomposite; modprobe usb_f_acm; modprobe cdc_acm
if easecam-gadget start; then ok "easecam-gadget start on $(ls /sys/class/udc)"; else bad "easecam-gadget start"; fi
if waitfor /dev/ttyACM0 && waitfor /dev/ttyGS0; then
    dev=""
    for d in /sys/bus/usb/devices/*; do
        [ "$(cat "$d/idVendor" 2>/dev/null)" = 1d6b ] && [ "$(cat "$d/idProduct")" = 0104 ] && dev=$d
    done
    got="$(cat "$dev/product" 2>/dev/null) $(cat "$dev/serial" 2>/dev/null) $(cat "$dev/bDeviceClass" 2>/dev/null) $(cat "$dev/manufacturer" 2>/dev/null)"
    if [ "$got" = "easecam 0123456789ab ef easecam project" ]; then
        ok "host enumerates 1d6b:0104 'easecam', serial = machine id, class ef (IAD)"
    else
        bad "host sees '$got' at '$dev'"
    fi
    if [ -e "/sys/bus/usb/drivers/cdc_acm/$(basename "$dev"):1.0" ]; then ok "cdc_acm bound"; else bad "cdc_acm not bound"; fi
    stty -F /dev/ttyGS0 raw -echo; stty -F /dev/ttyACM0 raw -echo
    (head -c 13 /dev/ttyGS0 > /tmp/got) & R=$!
    sleep 0.3; printf 'easecam hello' > /dev/ttyACM0; sleep 0.5; kill $R 2>/dev/null; wait $R 2>/dev/null
    if [ "$(cat /tmp/got)" = "easecam hello" ]; then ok "bytes /dev/ttyACM0 -> /dev/ttyGS0"; else bad "link bytes: '$(cat /tmp/got)'"; fi
else
    bad "no /dev/ttyACM0 or /dev/ttyGS0"; dmesg | tail -20
fi
echo "T_USB $(up)"

# ---------------- a take: vivid camera, CP2112 button and LED, easecamd ----------------
modprobe vivid n_devs=1 node_types=0x1 num_inputs=1 input_types=0x0   # one webcam-type capture input
modprobe hid_cp2112; modprobe uhid
mkfifo /run/gpioctl
cp2112sim /run/gpioctl 2> /run/sim.log &
i=0; while ! ls -d /sys/bus/hid/devices/*:10C4:EA90.*/gpiochip* > /dev/null 2>&1 && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
GC=""
for g in /sys/bus/hid/devices/*:10C4:EA90.*/gpiochip*; do [ -e "$g" ] && GC=$(basename "$g"); done
echo "0 1" > /run/gpioctl    # the button is released: the line is high (active low)
if [ -n "$GC" ] && waitfor "/dev/$GC" && waitfor /dev/video0; then
    cat > /tmp/easecamd.conf << CONF
[camera]
backend = v4l2
device = /dev/video0
[button]
chip = /dev/$GC
line = 0
[led]
chip = /dev/$GC
line = 1
[store]
path = /tmp/store
min_free_mb = 1
[link]
device = /dev/ttyGS0
[log]
level = debug
CONF
    easecamd --config /tmp/easecamd.conf > /run/easecamd.log 2>&1 & D=$!
    sleep 2
    # A click, until easecamd logs WHAT. hid-cp2112 finds edges by polling the emulated chip
    # through uhid; on a loaded machine a poll can come late enough to miss a short click, so a
    # missed click is repeated (at most 3 times, each reported).
    click_until() {
        n=$(grep -c "$1" /run/easecamd.log)
        for try in 1 2 3; do
            echo "0 0" > /run/gpioctl; sleep 0.4; echo "0 1" > /run/gpioctl
            i=0; while [ "$(grep -c "$1" /run/easecamd.log)" -le "$n" ] && [ $i -lt 200 ]; do sleep 0.1; i=$((i + 1)); done
            [ "$(grep -c "$1" /run/easecamd.log)" -gt "$n" ] && return 0
            echo "click $try not seen by easecamd (waiting for '$1')"
        done
        return 1
    }
    click_until 'recording (button)'; sleep 3; click_until 'stopped (button)'
    echo "T_CLICKS $(up)"
    # The analysis runs under emulation on a shared machine: allow minutes, not seconds.
    i=0; while [ ! -e /tmp/store/takes/take-000001/MANIFEST ] && [ $i -lt 3000 ]; do sleep 0.1; i=$((i + 1)); done
    sleep 0.5
    if easecam show /tmp/store/takes/take-000001 > /run/show.txt 2>&1; then
        ok "button -> V4L2 (vivid) -> stored take, verified by easecam show"
        head -n 12 /run/show.txt
    else
        bad "no verified take after $((i / 10)) s"; cat /run/show.txt
        echo "--- cp2112sim:"; tail -n 8 /run/sim.log
        echo "--- gpio:"; cat /sys/kernel/debug/gpio 2> /dev/null || { mount -t debugfs none /sys/kernel/debug && cat /sys/kernel/debug/gpio; }
        echo "--- easecamd (last lines):"; tail -n 8 /run/easecamd.log
    fi
    grep -vE 'debug: take 1: frame|camera lost' /run/easecamd.log | tail -n 25
    echo "easecamd: $(grep -c 'camera lost' /run/easecamd.log) 'camera lost' warnings"
    kill $D; sleep 2; kill -9 $D 2> /dev/null
else
    bad "cp2112 gpiochip or vivid missing"; cat /run/sim.log; dmesg | tail -20
fi
echo "T_TAKE $(up)"

if easecam-gadget stop && [ ! -e /sys/kernel/config/usb_gadget/easecam ]; then ok "easecam-gadget stop"; else bad "easecam-gadget stop"; fi
grep -q kil.dmesg /proc/cmdline && dmesg
echo "kil: $P passed, $F failed"
poweroff -f
