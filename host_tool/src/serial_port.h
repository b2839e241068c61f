// The host's end of the link: a byte stream with read timeouts. Real serial ports (the
// appliance's USB CDC-ACM port, also on macOS and Windows) go through libserialport; anything
// libserialport does not take (a pseudo-terminal of the simulated appliance, a pty relay)
// through termios. Both set raw 8N1 without flow control.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "easecam/common/expected.h"

namespace easecam::host {

class ByteLink {
public:
    virtual ~ByteLink() = default;
    // Reads what is there, waiting at most `timeout_ms` for the first byte. 0 bytes: timeout.
    // An error means the link is gone (cable pulled, device closed the pty).
    virtual Expected<std::size_t> read(std::span<uint8_t> buf, int timeout_ms) = 0;
    virtual Status write(std::span<const uint8_t> bytes) = 0;
    // Drops input that arrived before we started talking (bytes left by an earlier session).
    virtual void discard_input() = 0;
    virtual const std::string& name() const = 0;
    // "libserialport" or "termios": which backend carries the link.
    virtual const char* backend() const = 0;
};

// How a program shares a port. kExclusive (every easecam command): while this link is open,
// another easecam opening the same port is refused at once with port_busy_message() (an
// flock on the device node, root included; on a real serial port TIOCEXCL too, so that other
// programs' open() fails with EBUSY). kShared takes no lock: a program that does not care, as a
// terminal program or a script (tests of the device's side use it).
enum class PortClaim { kExclusive, kShared };

// Opens `path` (a device node or a symlink to one): libserialport first, termios when
// libserialport refuses the port. The error names the path and the reason.
Expected<std::unique_ptr<ByteLink>> open_serial(const std::string& path, PortClaim claim = PortClaim::kExclusive);

// "PATH is busy: another program has it open (close it, or wait)": open_serial's error when
// another program holds the port.
std::string port_busy_message(const std::string& path);

// A serial port as libserialport sees it (USB details when it is a USB port).
struct PortFacts {
    std::string path;            // as found (/dev/ttyACM0, /dev/serial/by-id/..., /dev/easecam)
    std::string real_path;       // symlinks resolved
    std::string description;     // libserialport's, or ""
    int usb_vid = -1;
    int usb_pid = -1;
    std::string usb_serial;
    std::string usb_product;
};

// Ports that may be an easecam: /dev/easecam (udev rule), /dev/serial/by-id/*, /dev/ttyACM*,
// every USB port libserialport lists, and the paths in $EASECAM_SCAN (colon-separated, globs
// allowed; e.g. the simulated appliance's pty). One entry per real device, by-id names and
// the udev symlink preferred as `path`.
std::vector<PortFacts> candidate_ports();

}  // namespace easecam::host
