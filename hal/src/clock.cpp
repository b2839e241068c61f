#include "easecam/hal/clock.h"

#include <ctime>

namespace easecam::hal {

int64_t MonotonicClock::now_ns() const {
    timespec ts{};
    ::clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

}  // namespace easecam::hal
