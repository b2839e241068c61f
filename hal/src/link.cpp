#include "easecam/hal/link.h"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace easecam::hal {

namespace {

speed_t baud_constant(int baud) {
    switch (baud) {
        case 9600: return B9600;
        case 19200: return B19200;
        case 38400: return B38400;
        case 57600: return B57600;
        case 115200: return B115200;
        case 230400: return B230400;
        case 460800: return B460800;
        case 921600: return B921600;
        default: return B0;
    }
}

Status make_raw(int fd, speed_t speed, const std::string& what) {
    termios t{};
    if (::tcgetattr(fd, &t) != 0) return errno_error("cannot read terminal settings of", what);
    ::cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    if (speed != B0) {
        ::cfsetispeed(&t, speed);
        ::cfsetospeed(&t, speed);
    }
    if (::tcsetattr(fd, TCSANOW, &t) != 0) return errno_error("cannot set raw mode on", what);
    return {};
}

}  // namespace

Expected<std::size_t> read_nonblocking(int fd, std::span<uint8_t> out, const std::string& what) {
    for (;;) {
        const ssize_t n = ::read(fd, out.data(), out.size());
        if (n >= 0) return static_cast<std::size_t>(n);
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) return std::size_t{0};
        return errno_error("cannot read from", what);
    }
}

Expected<std::size_t> write_nonblocking(int fd, std::span<const uint8_t> bytes, const std::string& what) {
    for (;;) {
        const ssize_t n = ::write(fd, bytes.data(), bytes.size());
        if (n >= 0) return static_cast<std::size_t>(n);
        if (errno == EINTR) continue;
        if (errno == EAGAIN || errno == EWOULDBLOCK) return std::size_t{0};
        return errno_error("cannot write to", what);
    }
}

Expected<SerialLink> SerialLink::open(const std::string& path, int baud) {
    const speed_t speed = baud_constant(baud);
    if (speed == B0) return make_error("serial port '" + path + "': unsupported baud rate " + std::to_string(baud));
    SerialLink link;
    link.path_ = path;
    link.fd_.reset(::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
    if (!link.fd_) return errno_error("cannot open serial port", path);
    if (Status s = make_raw(link.fd_.get(), speed, path); !s) return s.error();
    ::tcflush(link.fd_.get(), TCIOFLUSH);
    return link;
}

Expected<std::size_t> SerialLink::read(std::span<uint8_t> out) { return read_nonblocking(fd_.get(), out, path_); }
Expected<std::size_t> SerialLink::write(std::span<const uint8_t> bytes) {
    return write_nonblocking(fd_.get(), bytes, path_);
}

Expected<PtyLink> PtyLink::create(const std::string& symlink_path) {
    PtyLink link;
    link.master_.reset(::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
    if (!link.master_) return errno_error("cannot create", "pseudo-terminal");
    if (::grantpt(link.master_.get()) != 0 || ::unlockpt(link.master_.get()) != 0)
        return errno_error("cannot unlock", "pseudo-terminal");
    char name[128];
    if (::ptsname_r(link.master_.get(), name, sizeof name) != 0)
        return errno_error("cannot name", "pseudo-terminal");
    link.peer_path_ = name;
    link.peer_keepalive_.reset(::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
    if (!link.peer_keepalive_) return errno_error("cannot open", link.peer_path_);
    if (Status s = make_raw(link.peer_keepalive_.get(), B0, link.peer_path_); !s) return s.error();
    if (!symlink_path.empty()) {
        const std::string tmp = symlink_path + ".tmp";
        ::unlink(tmp.c_str());
        if (::symlink(name, tmp.c_str()) != 0) return errno_error("cannot create symlink", tmp);
        if (::rename(tmp.c_str(), symlink_path.c_str()) != 0) {
            ::unlink(tmp.c_str());
            return errno_error("cannot create symlink", symlink_path);
        }
        link.symlink_ = symlink_path;
    }
    return link;
}

PtyLink::~PtyLink() {
    if (!symlink_.empty() && master_) {
        // Only our own symlink: another instance may have replaced it meanwhile.
        char target[128];
        const ssize_t n = ::readlink(symlink_.c_str(), target, sizeof target - 1);
        if (n > 0 && std::string(target, static_cast<std::size_t>(n)) == peer_path_) ::unlink(symlink_.c_str());
    }
}

Expected<std::size_t> PtyLink::read(std::span<uint8_t> out) { return read_nonblocking(master_.get(), out, peer_path_); }
Expected<std::size_t> PtyLink::write(std::span<const uint8_t> bytes) {
    return write_nonblocking(master_.get(), bytes, peer_path_);
}

}  // namespace easecam::hal
