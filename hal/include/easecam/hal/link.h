// Serial link to the host: a non-blocking byte stream. Backends: a termios serial port (the
// device side of the USB CDC-ACM gadget, /dev/ttyGS0) and a pseudo-terminal (simulation), whose
// peer path the host tool opens.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "easecam/common/expected.h"
#include "easecam/common/fd.h"

namespace easecam::hal {

class Link {
public:
    virtual ~Link() = default;
    virtual std::string describe() const = 0;
    virtual int fd() const = 0;  // poll for POLLIN (and POLLOUT while output is pending)
    // Bytes available now (0 when none); never blocks.
    virtual Expected<std::size_t> read(std::span<uint8_t> out) = 0;
    // Bytes accepted now (maybe fewer than given, 0 when the line is full); never blocks.
    virtual Expected<std::size_t> write(std::span<const uint8_t> bytes) = 0;
};

// A raw (cfmakeraw, 8N1) non-blocking termios port.
class SerialLink final : public Link {
public:
    static Expected<SerialLink> open(const std::string& path, int baud = 115200);
    std::string describe() const override { return "serial:" + path_; }
    int fd() const override { return fd_.get(); }
    Expected<std::size_t> read(std::span<uint8_t> out) override;
    Expected<std::size_t> write(std::span<const uint8_t> bytes) override;

private:
    SerialLink() = default;
    std::string path_;
    UniqueFd fd_;
};

// A pseudo-terminal in raw mode. The device keeps the peer open itself, so a host that opens
// and closes it causes no hang-up. With a symlink path, PATH -> /dev/pts/N is (re)made
// atomically and removed again when the link goes away.
class PtyLink final : public Link {
public:
    static Expected<PtyLink> create(const std::string& symlink_path = {});
    PtyLink(PtyLink&&) noexcept = default;
    PtyLink& operator=(PtyLink&&) noexcept = default;
    ~PtyLink() override;
    std::string describe() const override { return "pty:" + peer_path_; }
    int fd() const override { return master_.get(); }
    const std::string& peer_path() const { return peer_path_; }
    const std::string& symlink_path() const { return symlink_; }
    Expected<std::size_t> read(std::span<uint8_t> out) override;
    Expected<std::size_t> write(std::span<const uint8_t> bytes) override;

private:
    PtyLink() = default;
    UniqueFd master_;
    UniqueFd peer_keepalive_;
    std::string peer_path_;
    std::string symlink_;
};

// Both backends' reading and writing: EAGAIN is "nothing now".
Expected<std::size_t> read_nonblocking(int fd, std::span<uint8_t> out, const std::string& what);
Expected<std::size_t> write_nonblocking(int fd, std::span<const uint8_t> bytes, const std::string& what);

}  // namespace easecam::hal
