#!/bin/sh
# /init of the kernel-in-the-loop initramfs: the board's pieces against real kernel drivers.
#   usb:    board/gadget/easecam-gadget on configfs + dummy_hcd; the host side (cdc_acm)
#           enumerates it with the ids, strings and serial the host udev rule matches, and bytes
#           cross /dev/ttyACM0 -> /dev/ttyGS0
#   take:   easecamd with its V4L2 camera on vivid's output-to-capture loopback (vidfeed plays
#           /bin/gesture.y4m into it), its libgpiod button on the real hid-cp2112 driver (a CP2112
#           emulated through /dev/uhid), its LED on a second CP2112 line and its link on
#           /dev/ttyGS0: two clicks record a take, which is stored and verifies; `easecam pull`
#           on /dev/ttyACM0 copies it with its frames, and the library goes out to the host on
#           /dev/vda (a tar) for run-kil.sh's checks against the offline analysis
# Closing line: "kil guest: N passed, N failed" (run-kil.sh adds its own checks and prints the
# tier's "kil: N passed, N failed").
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

# ---------------- a take: vivid loopback camera, CP2112 button and LED, easecamd ----------------
# vivid with one HDMI input (/dev/video0) and one HDMI output (/dev/video1), scaler only (no crop
# or compose state); vidfeed sets the rest (DV timings, Loop Video, no OSD) and plays
# /bin/gesture.y4m into the output in lockstep with what easecamd captures.
modprobe vivid n_devs=1 node_types=0x101 num_inputs=1 input_types=0x3 num_outputs=1 output_types=0x1 \
    ccs_cap_mode=4 ccs_out_mode=4
modprobe hid_cp2112; modprobe uhid
mkfifo /run/gpioctl
cp2112sim /run/gpioctl 2> /run/sim.log &
i=0; while ! ls -d /sys/bus/hid/devices/*:10C4:EA90.*/gpiochip* > /dev/null 2>&1 && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
GC=""
for g in /sys/bus/hid/devices/*:10C4:EA90.*/gpiochip*; do [ -e "$g" ] && GC=$(basename "$g"); done
echo "0 1" > /run/gpioctl    # the button is released: the line is high (active low)
# waitlog FILE TEXT TENTHS: until FILE holds TEXT
waitlog() { i=0; while ! grep -q "$2" "$1" 2> /dev/null && [ $i -lt "$3" ]; do sleep 0.1; i=$((i + 1)); done; grep -q "$2" "$1"; }
# One click of the emulated button (0.4 s), then up to 20 s for easecamd to log WHAT. No retry:
# a click easecamd misses is a failure of the tier.
click() {
    echo "0 0" > /run/gpioctl; sleep 0.4; echo "0 1" > /run/gpioctl
    if waitlog /run/easecamd.log "$1" 200; then ok "button click -> easecamd: '$1'"; else bad "button click not seen: no '$1'"; return 1; fi
}
if [ -n "$GC" ] && waitfor "/dev/$GC" && waitfor /dev/video1 && grep -q vid-cap /sys/class/video4linux/video0/name; then
    vidfeed /dev/video0 /dev/video1 /bin/gesture.y4m > /run/feed.log 2>&1 & FEED=$!
    if waitlog /run/feed.log "FEED READY" 100; then grep "FEED READY" /run/feed.log; else bad "vidfeed: $(cat /run/feed.log)"; fi
    cat > /tmp/easecamd.conf << CONF
[camera]
backend = v4l2
device = /dev/video0
pixel_format = GREY
size = 160x120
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
[analysis]
marker = 50,60
[log]
level = debug
CONF
    easecamd --config /tmp/easecamd.conf > /run/easecamd.log 2>&1 & D=$!
    waitlog /run/easecamd.log "ready" 300 || bad "easecamd not ready"
    sleep 1
    if click 'recording (button)'; then
        kill -USR1 $FEED    # play the gesture, one recorded frame per captured frame
        # Under emulation a recorded frame costs easecamd about 40-70 ms, more on a loaded host: minutes allowed.
        if waitlog /run/feed.log "FEED DONE" 3000; then ok "$(grep 'FEED DONE' /run/feed.log)"; else bad "vidfeed did not finish: $(tail -n 2 /run/feed.log)"; fi
        sleep 0.5
        click 'stopped (button)'
    fi
    echo "T_CLICKS $(up)"
    waitlog /run/easecamd.log "take 1: stored" 3000
    if easecam show /tmp/store/takes/take-000001 > /run/show.txt 2>&1; then
        ok "button -> V4L2 (vivid loopback) -> stored take, verified by easecam show"
        head -n 12 /run/show.txt
    else
        bad "no verified take"; cat /run/show.txt
        echo "--- cp2112sim:"; tail -n 8 /run/sim.log
        echo "--- vidfeed:"; tail -n 4 /run/feed.log
    fi
    echo "T_TAKE $(up)"
    # The operator's side: the host tool pulls the take over the USB gadget (cdc_acm end).
    if easecam pull -p /dev/ttyACM0 -L /tmp/library --frames > /run/pull.txt 2>&1 &&
        easecam show /tmp/library/takes/take-000001 > /dev/null 2>&1; then
        ok "easecam pull over /dev/ttyACM0 (USB CDC-ACM gadget): take 1 with its frames, verified"
    else
        bad "easecam pull over /dev/ttyACM0"
    fi
    cat /run/pull.txt
    echo "T_PULL $(up)"
    grep -vE 'debug: take 1: frame|camera lost' /run/easecamd.log | tail -n 25
    echo "easecamd: $(grep -c 'camera lost' /run/easecamd.log) 'camera lost' warnings (vivid ticks at 59.94 Hz, easecamd takes frames slower under emulation)"
    kill $D $FEED; sleep 1; kill -9 $D $FEED 2> /dev/null
else
    bad "cp2112 gpiochip or vivid nodes missing"; cat /run/sim.log; dmesg | tail -20
fi

# ---------------- the pulled library out to the host (raw virtio disk, a tar) ----------------
modprobe virtio_pci; modprobe virtio_blk
if waitfor /dev/vda 50 && [ -d /tmp/library ]; then
    tar -c -f - -C /tmp library | dd of=/dev/vda bs=64k conv=fsync 2> /dev/null && echo "OUT library written to /dev/vda"
else
    bad "no /dev/vda for the host, or no library"
fi

if easecam-gadget stop && [ ! -e /sys/kernel/config/usb_gadget/easecam ]; then ok "easecam-gadget stop"; else bad "easecam-gadget stop"; fi
grep -q kil.dmesg /proc/cmdline && dmesg
echo "kil guest: $P passed, $F failed"
poweroff -f
