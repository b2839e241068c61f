// Status LED: on or off. Blink patterns are the firmware's (firmware/src/led_pattern.h).
#pragma once

#include <string>

#include "easecam/common/expected.h"

namespace easecam::hal {

class StatusLed {
public:
    virtual ~StatusLed() = default;
    virtual std::string describe() const = 0;
    virtual Status set(bool on) = 0;
};

// The simulation's LED: logs each change (debug level) and counts them for tests.
class SimLed final : public StatusLed {
public:
    std::string describe() const override { return "simulated"; }
    Status set(bool on) override;
    bool on() const { return on_; }
    int changes() const { return changes_; }

private:
    bool on_ = false;
    int changes_ = 0;
};

}  // namespace easecam::hal
