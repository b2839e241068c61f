// Status LED patterns: what the designer sees. A pattern is a repeating list of on/off phases;
// LedDriver turns a pattern and a start time into the LED level now and the time of the next
// change (so the event loop sleeps exactly until then).
#pragma once

#include <cstdint>

#include "easecam/hal/clock.h"
#include "easecam/hal/led.h"

namespace easecam::firmware {

enum class LedPattern {
    kOff,            // idle
    kOn,             // recording
    kBlink,          // analysing: 4 Hz
    kStored,         // take stored: three quick flashes, then off
    kRejected,       // last take marked rejected: one long flash, then off
    kNoGesture,      // take stored, but no gesture found in it: two slow flashes, then off
    kErrorCamera,    // two flashes every 2 s
    kErrorStorage,   // three flashes every 2 s
    kErrorConfig,    // fast 10 Hz blink
    kSettingsFallback,  // started with the last working settings: the 10 Hz blink for 3 s, then off
};

const char* led_pattern_name(LedPattern p);

class LedDriver {
public:
    explicit LedDriver(hal::StatusLed* led) : led_(led) {}
    void set(LedPattern pattern, int64_t now_ns);
    // Applies the level due at `now_ns`; returns the time of the next change (kNever if none).
    int64_t update(int64_t now_ns);
    int64_t next_change_ns() const { return next_; }
    LedPattern pattern() const { return pattern_; }
    bool on() const { return on_; }
    // Level of `pattern` at `t_ns` after it started, and when that level ends (kNever: for ever).
    static bool level_at(LedPattern pattern, int64_t t_ns, int64_t& until_ns);

private:
    hal::StatusLed* led_;
    LedPattern pattern_ = LedPattern::kOff;
    int64_t start_ = 0;
    int64_t next_ = hal::kNever;
    bool on_ = false;
    bool applied_ = false;
};

}  // namespace easecam::firmware
