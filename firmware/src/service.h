// systemd integration when easecamd runs as a service (libsystemd, optional at build time):
// readiness, a status line, and the watchdog. Without libsystemd, or outside systemd, these do
// nothing.
#pragma once

#include <cstdint>

namespace easecam::firmware::service {

void ready();
void status(const char* text);
void stopping();
// The watchdog period systemd asked for ($WATCHDOG_USEC), 0 if none.
int64_t watchdog_period_ns();
void watchdog_ping();
bool available();  // built with libsystemd

}  // namespace easecam::firmware::service
