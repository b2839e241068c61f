#include "easecam/hal/gpio.h"

#include <cerrno>

#include "easecam/common/fd.h"

namespace easecam::hal {

namespace {

constexpr const char* kConsumer = "easecamd";

std::string line_name(const GpioLineOptions& o) { return o.chip + ":" + std::to_string(o.offset); }

}  // namespace

Expected<std::unique_ptr<GpioButton>> GpioButton::open(const GpioLineOptions& options, GpioSys& sys) {
    std::unique_ptr<GpioButton> b(new GpioButton(options, sys));
    b->line_ = sys.request_input(options.chip, options.offset, kConsumer, options.pull_up, options.active_low);
    if (b->line_ < 0) return errno_error("cannot request button line", line_name(options));
    b->fd_ = sys.event_fd(b->line_);
    if (b->fd_ < 0) return errno_error("no event descriptor for button line", line_name(options));
    const int v = sys.get_value(b->line_);
    if (v < 0) return errno_error("cannot read button line", line_name(options));
    b->pressed_at_open_ = v == 1;
    return b;
}

GpioButton::~GpioButton() {
    if (line_ >= 0) sys_.release(line_);
}

std::string GpioButton::describe() const { return "gpio:" + line_name(options_); }

Expected<std::size_t> GpioButton::read_edges(int64_t, std::span<ButtonEdge> out) {
    GpioSys::Event events[16];
    const unsigned want = static_cast<unsigned>(std::min<std::size_t>(out.size(), 16));
    const int n = sys_.read_events(line_, events, want);
    if (n < 0) {
        if (errno == EAGAIN) return std::size_t{0};
        return errno_error("cannot read events of button line", line_name(options_));
    }
    for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = {events[i].rising, events[i].timestamp_ns};
    return static_cast<std::size_t>(n);
}

Expected<std::unique_ptr<GpioLed>> GpioLed::open(const GpioLineOptions& options, GpioSys& sys) {
    std::unique_ptr<GpioLed> led(new GpioLed(options, sys));
    led->line_ = sys.request_output(options.chip, options.offset, kConsumer, options.active_low, 0);
    if (led->line_ < 0) return errno_error("cannot request LED line", line_name(options));
    return led;
}

GpioLed::~GpioLed() {
    if (line_ >= 0) {
        sys_.set_value(line_, 0);
        sys_.release(line_);
    }
}

std::string GpioLed::describe() const { return "gpio:" + line_name(options_); }

Status GpioLed::set(bool on) {
    if (on == on_) return {};
    if (sys_.set_value(line_, on ? 1 : 0) != 0) return errno_error("cannot set LED line", line_name(options_));
    on_ = on;
    return {};
}

}  // namespace easecam::hal
