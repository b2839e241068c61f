#include "easecam/hal/led.h"

#include "easecam/common/log.h"

namespace easecam::hal {

Status SimLed::set(bool on) {
    if (on == on_) return {};
    on_ = on;
    ++changes_;
    EC_DEBUG("led: %s", on ? "on" : "off");
    return {};
}

}  // namespace easecam::hal
