// easecam_fault_relay: a bad cable between two pseudo-terminals, for the link's fault tests.
// It opens the device's pty (--device, e.g. the path easecamd --link made), offers the host a
// pty of its own (--host-link symlink), and forwards bytes both ways, damaging them at set
// rates (flip, drop, duplicate, insert), stalling now and then, and cutting the line after set
// numbers of host-bound bytes (the host's end hangs up, as when a cable is pulled; a new pty
// then takes the symlink, as when it is plugged in again). Runs until SIGTERM/SIGINT; prints
// its counters on exit (and to --stats FILE).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <deque>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "easecam/hal/link.h"
#include "protocol/byte_faults.h"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

int64_t now_ms() {
    using namespace std::chrono;
    return duration_cast<milliseconds>(steady_clock::now().time_since_epoch()).count();
}

struct Direction {
    std::string queue;  // damaged bytes waiting to be written
    easecam::test::FaultCounts counts;
    uint64_t forwarded = 0;
};

int open_device(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return -1;
    termios t{};
    if (::tcgetattr(fd, &t) == 0) {
        ::cfmakeraw(&t);
        ::tcsetattr(fd, TCSANOW, &t);
    }
    return fd;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"A fault-injecting relay between two pseudo-terminals (tests of the easecam link)"};
    std::string device, host_link, stats_path;
    double rate = 0, flip = -1, drop = -1, dup = -1, insert = -1;
    uint64_t stall_every = 0;
    int stall_ms = 0;
    std::vector<uint64_t> cuts;
    uint32_t seed = 1;
    app.add_option("--device", device, "The device's pty (path or symlink)")->required();
    app.add_option("--host-link", host_link, "Symlink to make for the host's pty")->required();
    app.add_option("--rate", rate, "Byte error rate, split evenly over flip, drop, duplicate, insert");
    app.add_option("--flip", flip, "Rate of one-bit flips (overrides --rate's share)");
    app.add_option("--drop", drop, "Rate of lost bytes");
    app.add_option("--duplicate", dup, "Rate of doubled bytes");
    app.add_option("--insert", insert, "Rate of inserted random bytes");
    app.add_option("--stall-every", stall_every, "Stall after every N host-bound bytes");
    app.add_option("--stall-ms", stall_ms, "Length of each stall");
    app.add_option("--cut-after", cuts, "Cut the line after this many host-bound bytes (repeatable, ascending)");
    app.add_option("--seed", seed, "Random seed");
    app.add_option("--stats", stats_path, "Write the counters to this file on exit");
    CLI11_PARSE(app, argc, argv);

    auto faults = easecam::test::ByteFaults::mixed(rate);
    if (flip >= 0) faults.flip = flip;
    if (drop >= 0) faults.drop = drop;
    if (dup >= 0) faults.duplicate = dup;
    if (insert >= 0) faults.insert = insert;
    std::sort(cuts.begin(), cuts.end());

    struct sigaction sa {};
    sa.sa_handler = on_signal;
    ::sigaction(SIGTERM, &sa, nullptr);
    ::sigaction(SIGINT, &sa, nullptr);
    ::signal(SIGPIPE, SIG_IGN);

    const int dev = open_device(device);
    if (dev < 0) {
        std::fprintf(stderr, "easecam_fault_relay: cannot open %s: %s\n", device.c_str(), std::strerror(errno));
        return 1;
    }
    auto make_host = [&]() -> std::optional<easecam::hal::PtyLink> {
        auto p = easecam::hal::PtyLink::create(host_link);
        if (!p) {
            std::fprintf(stderr, "easecam_fault_relay: %s\n", p.error().message.c_str());
            return std::nullopt;
        }
        return std::move(p.value());
    };
    auto host = make_host();
    if (!host) return 1;
    std::mt19937 rng(seed);
    Direction to_host, to_device;
    uint64_t cuts_done = 0;
    uint64_t stalls = 0;
    int64_t stalled_until = 0;
    uint64_t next_stall = stall_every;
    std::vector<uint8_t> buf(4096);
    while (!g_stop) {
        const bool stalled = now_ms() < stalled_until;
        pollfd fds[2] = {{dev, static_cast<short>(POLLIN | (!to_device.queue.empty() ? POLLOUT : 0)), 0},
                         {host->fd(), static_cast<short>(POLLIN | (!to_host.queue.empty() && !stalled ? POLLOUT : 0)), 0}};
        ::poll(fds, 2, stalled ? 5 : 50);
        // device -> host
        if (fds[0].revents & POLLIN) {
            const ssize_t n = ::read(dev, buf.data(), buf.size());
            if (n > 0)
                easecam::test::apply_faults({reinterpret_cast<const char*>(buf.data()), std::size_t(n)}, faults, rng,
                                            to_host.queue, to_host.counts);
        }
        // host -> device
        if (fds[1].revents & POLLIN) {
            auto n = host->read(buf);
            if (n && *n > 0)
                easecam::test::apply_faults({reinterpret_cast<const char*>(buf.data()), *n}, faults, rng,
                                            to_device.queue, to_device.counts);
        }
        if (!to_device.queue.empty()) {
            const ssize_t n = ::write(dev, to_device.queue.data(), to_device.queue.size());
            if (n > 0) {
                to_device.queue.erase(0, std::size_t(n));
                to_device.forwarded += uint64_t(n);
            }
        }
        if (!to_host.queue.empty() && now_ms() >= stalled_until) {
            std::size_t len = to_host.queue.size();
            if (cuts_done < cuts.size()) len = std::min<uint64_t>(len, cuts[cuts_done] - std::min(cuts[cuts_done], to_host.forwarded));
            if (stall_every) len = std::min<uint64_t>(len, next_stall - std::min(next_stall, to_host.forwarded));
            auto n = len ? host->write({reinterpret_cast<const uint8_t*>(to_host.queue.data()), len}) : easecam::Expected<std::size_t>(std::size_t{0});
            if (n && *n > 0) {
                to_host.queue.erase(0, *n);
                to_host.forwarded += *n;
            }
            if (stall_every && to_host.forwarded >= next_stall) {
                stalled_until = now_ms() + stall_ms;
                next_stall += stall_every;
                ++stalls;
            }
            if (cuts_done < cuts.size() && to_host.forwarded >= cuts[cuts_done]) {
                // Pull the cable: the host's end hangs up; plug it in again on a new pty.
                ++cuts_done;
                host.reset();
                to_host.queue.clear();
                to_device.queue.clear();
                host = make_host();
                if (!host) return 1;
            }
        }
    }
    char line[512];
    std::snprintf(line, sizeof line,
                  "relay: to host %llu bytes (%llu flipped, %llu dropped, %llu duplicated, %llu inserted); "
                  "to device %llu bytes (%llu flipped, %llu dropped, %llu duplicated, %llu inserted); %llu stalls, %llu cuts\n",
                  (unsigned long long)to_host.counts.bytes, (unsigned long long)to_host.counts.flipped,
                  (unsigned long long)to_host.counts.dropped, (unsigned long long)to_host.counts.duplicated,
                  (unsigned long long)to_host.counts.inserted, (unsigned long long)to_device.counts.bytes,
                  (unsigned long long)to_device.counts.flipped, (unsigned long long)to_device.counts.dropped,
                  (unsigned long long)to_device.counts.duplicated, (unsigned long long)to_device.counts.inserted,
                  (unsigned long long)stalls, (unsigned long long)cuts_done);
    std::fputs(line, stderr);
    if (!stats_path.empty())
        if (std::FILE* f = std::fopen(stats_path.c_str(), "w")) {
            std::fputs(line, f);
            std::fclose(f);
        }
    ::close(dev);
    return 0;
}
