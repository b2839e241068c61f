#include "serial_port.h"

#include <fcntl.h>
#include <glob.h>
#include <libserialport.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <map>

namespace easecam::host {
namespace {

std::string real_path_of(const std::string& path) {
    char buf[PATH_MAX];
    return ::realpath(path.c_str(), buf) ? std::string(buf) : path;
}

// Takes the port for this program (PortClaim::kExclusive). The flock keeps every other easecam
// off, root included, and goes with the descriptor (a crashed easecam leaves no lock behind).
// TIOCEXCL also keeps other programs off a real port (their open() fails with EBUSY, root's
// excepted); not on a pseudo-terminal, whose other side (easecamd --sim) keeps it open, so
// that a flag left by a crashed host would lock everyone out until the daemon restarts.
// Returns false only when another program holds the port.
bool claim_port(int fd, bool tty_exclusive) {
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK) return false;
    // A filesystem without flock leaves the port unguarded, not unusable.
    if (tty_exclusive) (void)::ioctl(fd, TIOCEXCL);
    return true;
}

// Undoes TIOCEXCL before the close: another program may still hold the port (ModemManager), and
// the flag lives as long as the tty does.
void release_port(int fd, bool tty_exclusive) {
    if (tty_exclusive) (void)::ioctl(fd, TIOCNXCL);
}

class SerialPortLink final : public ByteLink {
public:
    SerialPortLink(std::string name, sp_port* port, bool tty_exclusive)
        : name_(std::move(name)), port_(port), tty_exclusive_(tty_exclusive) {}
    ~SerialPortLink() override {
        if (int fd = -1; sp_get_port_handle(port_, &fd) == SP_OK) release_port(fd, tty_exclusive_);
        sp_close(port_);
        sp_free_port(port_);
    }
    Expected<std::size_t> read(std::span<uint8_t> buf, int timeout_ms) override {
        const int n = sp_blocking_read_next(port_, buf.data(), buf.size(), unsigned(std::max(timeout_ms, 1)));
        if (n < 0) return make_error("lost the link on " + name_ + ": " + last_error());
        return static_cast<std::size_t>(n);
    }
    Status write(std::span<const uint8_t> bytes) override {
        const int n = sp_blocking_write(port_, bytes.data(), bytes.size(), 2000);
        if (n < 0) return make_error("cannot write to " + name_ + ": " + last_error());
        if (static_cast<std::size_t>(n) != bytes.size())
            return make_error("cannot write to " + name_ + ": the device takes no data (2 s)");
        return {};
    }
    void discard_input() override { sp_flush(port_, SP_BUF_INPUT); }
    const std::string& name() const override { return name_; }
    const char* backend() const override { return "libserialport"; }

private:
    static std::string last_error() {
        char* msg = sp_last_error_message();
        std::string s = msg ? msg : "unknown error";
        sp_free_error_message(msg);
        return s;
    }
    std::string name_;
    sp_port* port_;
    bool tty_exclusive_;
};

class TermiosLink final : public ByteLink {
public:
    TermiosLink(std::string name, int fd, bool tty_exclusive)
        : name_(std::move(name)), fd_(fd), tty_exclusive_(tty_exclusive) {}
    ~TermiosLink() override {
        release_port(fd_, tty_exclusive_);
        ::close(fd_);
    }
    Expected<std::size_t> read(std::span<uint8_t> buf, int timeout_ms) override {
        pollfd p{fd_, POLLIN, 0};
        int r;
        do r = ::poll(&p, 1, timeout_ms);
        while (r < 0 && errno == EINTR);
        if (r < 0) return make_error("lost the link on " + name_ + ": " + std::strerror(errno));
        if (r == 0) return std::size_t{0};
        if (!(p.revents & POLLIN) && (p.revents & (POLLHUP | POLLERR | POLLNVAL)))
            return make_error("lost the link on " + name_ + ": the other end closed it");
        ssize_t n;
        do n = ::read(fd_, buf.data(), buf.size());
        while (n < 0 && errno == EINTR);
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return std::size_t{0};
        if (n < 0) return make_error("lost the link on " + name_ + ": " + std::strerror(errno));
        if (n == 0) return make_error("lost the link on " + name_ + ": the other end closed it");
        return static_cast<std::size_t>(n);
    }
    Status write(std::span<const uint8_t> bytes) override {
        std::size_t done = 0;
        while (done < bytes.size()) {
            const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
            if (n > 0) {
                done += static_cast<std::size_t>(n);
                continue;
            }
            if (n < 0 && errno == EINTR) continue;
            if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
                pollfd p{fd_, POLLOUT, 0};
                if (::poll(&p, 1, 2000) <= 0)
                    return make_error("cannot write to " + name_ + ": the device takes no data (2 s)");
                continue;
            }
            return make_error("cannot write to " + name_ + ": " + std::strerror(errno));
        }
        return {};
    }
    void discard_input() override { ::tcflush(fd_, TCIFLUSH); }
    const std::string& name() const override { return name_; }
    const char* backend() const override { return "termios"; }

private:
    std::string name_;
    int fd_;
    bool tty_exclusive_;
};

// What opening a port came to: the link, or why not (busy: another program holds it).
struct Opened {
    std::unique_ptr<ByteLink> link;
    std::string why;
    bool busy = false;
};

Opened open_with_serialport(const std::string& path, PortClaim claim) {
    Opened out;
    sp_port* port = nullptr;
    if (sp_get_port_by_name(real_path_of(path).c_str(), &port) != SP_OK) {
        out.why = "libserialport does not know it";
        return out;
    }
    if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
        out.busy = sp_last_error_code() == EBUSY;  // TIOCEXCL of another program
        char* msg = sp_last_error_message();
        out.why = msg ? msg : "open failed";
        sp_free_error_message(msg);
        sp_free_port(port);
        return out;
    }
    const bool exclusive = claim == PortClaim::kExclusive;
    int fd = -1;
    if (exclusive && sp_get_port_handle(port, &fd) == SP_OK && !claim_port(fd, /*tty_exclusive=*/true)) {
        sp_close(port);
        sp_free_port(port);
        out.busy = true;
        return out;
    }
    // CDC-ACM ignores the rate; a real UART in between would not.
    sp_set_baudrate(port, 115200);
    sp_set_bits(port, 8);
    sp_set_parity(port, SP_PARITY_NONE);
    sp_set_stopbits(port, 1);
    sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE);
    out.link.reset(new SerialPortLink(path, port, exclusive && fd >= 0));
    return out;
}

bool is_pty(const std::string& real) { return real.rfind("/dev/pts/", 0) == 0; }

Expected<std::unique_ptr<ByteLink>> open_with_termios(const std::string& path, PortClaim claim) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0 && errno == EBUSY) return make_error(port_busy_message(path));
    if (fd < 0) return make_error("cannot open " + path + ": " + std::strerror(errno));
    // Before any setting: a port another easecam holds is left as that one set it.
    const bool tty_exclusive = claim == PortClaim::kExclusive && !is_pty(real_path_of(path));
    if (claim == PortClaim::kExclusive && !claim_port(fd, tty_exclusive)) {
        ::close(fd);
        return make_error(port_busy_message(path));
    }
    termios t{};
    if (::tcgetattr(fd, &t) != 0) {
        const std::string e = std::strerror(errno);
        release_port(fd, tty_exclusive);
        ::close(fd);
        return make_error(path + " is not a serial port: " + e);
    }
    ::cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS);
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    ::cfsetispeed(&t, B115200);
    ::cfsetospeed(&t, B115200);
    if (::tcsetattr(fd, TCSANOW, &t) != 0) {
        const std::string e = std::strerror(errno);
        release_port(fd, tty_exclusive);
        ::close(fd);
        return make_error("cannot set up " + path + ": " + e);
    }
    return std::unique_ptr<ByteLink>(new TermiosLink(path, fd, tty_exclusive));
}

std::vector<std::string> glob_paths(const std::string& pattern) {
    std::vector<std::string> out;
    glob_t g{};
    if (::glob(pattern.c_str(), 0, nullptr, &g) == 0)
        for (std::size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
    ::globfree(&g);
    return out;
}

}  // namespace

std::string port_busy_message(const std::string& path) {
    return path + " is busy: another program has it open (close it, or wait)";
}

Expected<std::unique_ptr<ByteLink>> open_serial(const std::string& path, PortClaim claim) {
    if (::access(path.c_str(), F_OK) != 0) return make_error("no such port: " + path);
    std::string why;
    if (!is_pty(real_path_of(path))) {
        Opened sp = open_with_serialport(path, claim);
        if (sp.link) return std::move(sp.link);
        if (sp.busy) return make_error(port_busy_message(path));
        why = sp.why;
    }
    auto t = open_with_termios(path, claim);
    if (!t && !why.empty() && t.error().message != port_busy_message(path))
        return make_error(t.error().message + " (libserialport: " + why + ")");
    return t;
}

std::vector<PortFacts> candidate_ports() {
    std::vector<std::string> found;
    for (const char* pattern : {"/dev/easecam", "/dev/easecam*", "/dev/serial/by-id/*", "/dev/ttyACM*"})
        for (auto& p : glob_paths(pattern)) found.push_back(p);
    if (const char* extra = std::getenv("EASECAM_SCAN")) {
        std::string list = extra;
        std::size_t start = 0;
        while (start <= list.size()) {
            const std::size_t end = std::min(list.find(':', start), list.size());
            const std::string item = list.substr(start, end - start);
            if (!item.empty())
                for (auto& p : glob_paths(item)) found.push_back(p);
            start = end + 1;
        }
    }
    sp_port** ports = nullptr;
    std::map<std::string, PortFacts> usb;  // by real path
    if (sp_list_ports(&ports) == SP_OK) {
        for (sp_port** p = ports; *p; ++p) {
            PortFacts f;
            f.path = sp_get_port_name(*p);
            f.real_path = real_path_of(f.path);
            if (const char* d = sp_get_port_description(*p)) f.description = d;
            if (sp_get_port_transport(*p) == SP_TRANSPORT_USB) {
                sp_get_port_usb_vid_pid(*p, &f.usb_vid, &f.usb_pid);
                if (const char* s = sp_get_port_usb_serial(*p)) f.usb_serial = s;
                if (const char* s = sp_get_port_usb_product(*p)) f.usb_product = s;
                found.push_back(f.path);
            }
            usb[f.real_path] = f;
        }
        sp_free_port_list(ports);
    }
    // One entry per real device; the most telling name wins: udev symlink, by-id, then plain.
    auto rank = [](const std::string& p) {
        if (p.rfind("/dev/easecam", 0) == 0) return 0;
        if (p.rfind("/dev/serial/by-id/", 0) == 0) return 1;
        return 2;
    };
    std::map<std::string, PortFacts> by_real;
    for (const std::string& p : found) {
        const std::string real = real_path_of(p);
        auto it = by_real.find(real);
        if (it != by_real.end() && rank(it->second.path) <= rank(p)) continue;
        PortFacts f;
        if (auto u = usb.find(real); u != usb.end()) f = u->second;
        f.path = p;
        f.real_path = real;
        by_real[real] = f;
    }
    std::vector<PortFacts> out;
    for (auto& [real, f] : by_real) out.push_back(f);
    std::sort(out.begin(), out.end(), [](const PortFacts& a, const PortFacts& b) { return a.path < b.path; });
    return out;
}

}  // namespace easecam::host
