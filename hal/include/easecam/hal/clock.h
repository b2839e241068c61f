// Time for the firmware: nanoseconds on one monotonic timeline. Camera frames, button edges and
// timers are all stamped on it, so the take logic can be run on a virtual clock (the fast
// simulation, the tests) exactly as on the real one.
#pragma once

#include <cstdint>
#include <limits>

namespace easecam::hal {

inline constexpr int64_t kNever = std::numeric_limits<int64_t>::max();
inline constexpr int64_t kNsPerMs = 1000000;
inline constexpr int64_t kNsPerSecond = 1000000000;

class Clock {
public:
    virtual ~Clock() = default;
    virtual int64_t now_ns() const = 0;
};

// CLOCK_MONOTONIC, the clock V4L2, libgpiod and libcamera stamp events with.
class MonotonicClock final : public Clock {
public:
    int64_t now_ns() const override;
};

// A clock that moves only when told (fast simulation, tests). Never goes backwards.
class ManualClock final : public Clock {
public:
    explicit ManualClock(int64_t start_ns = 0) : now_(start_ns) {}
    int64_t now_ns() const override { return now_; }
    void advance_to(int64_t t_ns) {
        if (t_ns > now_) now_ = t_ns;
    }
    void advance_by(int64_t dt_ns) { now_ += dt_ns; }

private:
    int64_t now_;
};

}  // namespace easecam::hal
