#include "service.h"

#if EASECAM_HAVE_SYSTEMD
#include <systemd/sd-daemon.h>
#endif

#include <cstdio>

namespace easecam::firmware::service {

#if EASECAM_HAVE_SYSTEMD
void ready() { sd_notify(0, "READY=1"); }
void status(const char* text) {
    char line[256];
    std::snprintf(line, sizeof line, "STATUS=%s", text);
    sd_notify(0, line);
}
void stopping() { sd_notify(0, "STOPPING=1"); }
int64_t watchdog_period_ns() {
    uint64_t usec = 0;
    return sd_watchdog_enabled(0, &usec) > 0 ? static_cast<int64_t>(usec) * 1000 : 0;
}
void watchdog_ping() { sd_notify(0, "WATCHDOG=1"); }
bool available() { return true; }
#else
void ready() {}
void status(const char*) {}
void stopping() {}
int64_t watchdog_period_ns() { return 0; }
void watchdog_ping() {}
bool available() { return false; }
#endif

}  // namespace easecam::firmware::service
