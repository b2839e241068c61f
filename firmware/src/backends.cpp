#include "backends.h"

#include "easecam/common/log.h"
#include "easecam/hal/libcamera_camera.h"
#include "easecam/hal/scripted_button.h"
#include "easecam/hal/v4l2_camera.h"

namespace easecam::firmware {

hal::GpioSys* gpio_or_system(hal::GpioSys* gpio) { return gpio ? gpio : hal::system_gpio(); }

hal::RecordedCameraOptions recorded_options(const Config::Camera& camera) {
    hal::RecordedCameraOptions o;
    o.path = camera.frames;
    o.realtime = camera.realtime;
    o.drop_frames = camera.drop;
    o.stalls = camera.stall;
    return o;
}

Expected<CameraChoice> make_camera(const Config::Camera& camera, const hal::Clock& clock,
                                   const CameraFactory& factory) {
    CameraChoice c;
    if (factory) {
        c.camera = factory(clock);
        c.ends_with_file = true;
        return c;
    }
    switch (camera.backend) {
        case CameraBackend::kV4l2:
            c.camera = std::make_unique<hal::V4l2Camera>(
                hal::V4l2Options{camera.device, camera.pixel_format, camera.buffers});
            break;
        case CameraBackend::kLibcamera:
            c.camera = hal::make_libcamera_camera({camera.id, camera.buffers});
            if (!c.camera) return make_error("camera.backend = libcamera, but easecamd was built without libcamera");
            break;
        case CameraBackend::kRecorded:
            c.camera = std::make_unique<hal::RecordedCamera>(recorded_options(camera), clock);
            c.ends_with_file = true;
            c.plays_configured_file = true;
            break;
    }
    return c;
}

Expected<std::unique_ptr<hal::GpioButton>> make_gpio_button(const Config::Button& button, hal::GpioSys* gpio) {
    hal::GpioSys* sys = gpio_or_system(gpio);
    if (!sys) return make_error("button.backend = gpio, but easecamd was built without libgpiod");
    return hal::GpioButton::open(button.line, *sys);
}

Expected<std::unique_ptr<hal::Button>> make_button(const Config::Button& button, hal::GpioSys* gpio) {
    switch (button.backend) {
        case ButtonBackend::kGpio: {
            auto b = make_gpio_button(button, gpio);
            if (!b) return b.error();
            if (b.value()->pressed_at_open())
                EC_WARN("button: %s reads pressed at start-up (stuck, or wrong active_low?)",
                        b.value()->describe().c_str());
            return std::unique_ptr<hal::Button>(std::move(b.value()));
        }
        case ButtonBackend::kScript: {
            auto sb = std::make_unique<hal::ScriptedButton>(std::vector<hal::ScriptEvent>{}, "fifo");
            if (!button.script.empty()) {
                auto loaded = hal::ScriptedButton::load(button.script);
                if (!loaded) return loaded.error();
                *sb = std::move(loaded.value());
            }
            if (!button.fifo.empty())
                if (Status s = sb->open_fifo(button.fifo); !s) return s.error();
            return std::unique_ptr<hal::Button>(std::move(sb));
        }
        case ButtonBackend::kNone: break;
    }
    return std::unique_ptr<hal::Button>();
}

Expected<std::unique_ptr<hal::StatusLed>> make_led(const Config::Led& led, hal::GpioSys* gpio) {
    switch (led.backend) {
        case LedBackend::kGpio: {
            hal::GpioSys* sys = gpio_or_system(gpio);
            if (!sys) {
                EC_WARN("led: built without libgpiod; no status LED");
                break;
            }
            auto l = hal::GpioLed::open(led.line, *sys);
            if (!l) {
                EC_WARN("led: %s; running without a status LED", l.error().message.c_str());
                break;
            }
            return std::unique_ptr<hal::StatusLed>(std::move(l.value()));
        }
        case LedBackend::kSim: return std::unique_ptr<hal::StatusLed>(std::make_unique<hal::SimLed>());
        case LedBackend::kNone: break;
    }
    return std::unique_ptr<hal::StatusLed>();
}

Expected<std::unique_ptr<hal::Link>> make_link(const Config::Link& link) {
    switch (link.backend) {
        case LinkBackend::kSerial: {
            auto l = hal::SerialLink::open(link.device, link.baud);
            if (!l) return l.error();
            return std::unique_ptr<hal::Link>(std::make_unique<hal::SerialLink>(std::move(l.value())));
        }
        case LinkBackend::kPty: {
            auto l = hal::PtyLink::create(link.symlink);
            if (!l) return l.error();
            return std::unique_ptr<hal::Link>(std::make_unique<hal::PtyLink>(std::move(l.value())));
        }
        case LinkBackend::kNone: break;
    }
    return std::unique_ptr<hal::Link>();
}

}  // namespace easecam::firmware
