// Backend selection: the one place that turns the configuration's `*.backend` keys into hal
// objects (docs/configuration.md lists the backends). One form for all: make_X(config section,
// what it needs) -> the object, nullptr for `none`, or why it cannot be made. The daemon only
// wires what these return.
#pragma once

#include <functional>
#include <memory>

#include "config.h"
#include "easecam/common/expected.h"
#include "easecam/hal/button.h"
#include "easecam/hal/camera.h"
#include "easecam/hal/clock.h"
#include "easecam/hal/gpio.h"
#include "easecam/hal/led.h"
#include "easecam/hal/link.h"
#include "easecam/hal/recorded_camera.h"

namespace easecam::firmware {

// Tests build the camera in place of camera.backend (fault injection); it gets the daemon's clock.
using CameraFactory = std::function<std::unique_ptr<hal::Camera>(const hal::Clock&)>;

struct CameraChoice {
    std::unique_ptr<hal::Camera> camera;
    // Its stream ends with its file (a recording, or a test's stream): the end of the
    // simulation, not a lost device.
    bool ends_with_file = false;
    // It plays camera.frames: a file that cannot be opened is a configuration error, which
    // will not heal by itself.
    bool plays_configured_file = false;
};

// The GPIO lines go through `gpio` (tests) or, when null, libgpiod.
hal::GpioSys* gpio_or_system(hal::GpioSys* gpio);

hal::RecordedCameraOptions recorded_options(const Config::Camera& camera);
Expected<CameraChoice> make_camera(const Config::Camera& camera, const hal::Clock& clock,
                                   const CameraFactory& factory);
Expected<std::unique_ptr<hal::GpioButton>> make_gpio_button(const Config::Button& button, hal::GpioSys* gpio);
Expected<std::unique_ptr<hal::Button>> make_button(const Config::Button& button, hal::GpioSys* gpio);
// Never fails: a missing LED is logged, and the appliance runs without one.
Expected<std::unique_ptr<hal::StatusLed>> make_led(const Config::Led& led, hal::GpioSys* gpio);
Expected<std::unique_ptr<hal::Link>> make_link(const Config::Link& link);

}  // namespace easecam::firmware
