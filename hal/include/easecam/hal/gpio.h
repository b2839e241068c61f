// The push button and the status LED on GPIO lines (libgpiod 1.6: a line by chip and offset,
// both-edge events, pull-up bias, active-low). The libgpiod calls go through GpioSys so the
// request/read/error logic is tested with a fake (tests/hal/test_gpio.cpp), as Pigweed tests its
// Linux GPIO backend.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "easecam/hal/button.h"
#include "easecam/hal/led.h"

namespace easecam::hal {

class GpioSys {
public:
    struct Event {
        bool rising = false;  // logical level rose (a press when the line is active-low)
        int64_t timestamp_ns = 0;
    };
    virtual ~GpioSys() = default;
    // A line handle (>= 0), or -1 with errno set.
    virtual int request_input(const std::string& chip, unsigned offset, const char* consumer, bool pull_up,
                              bool active_low) = 0;
    virtual int request_output(const std::string& chip, unsigned offset, const char* consumer, bool active_low,
                               int initial) = 0;
    virtual int event_fd(int line) = 0;
    // Events waiting on the line (count, or -1 with errno). Call only when event_fd() is readable.
    virtual int read_events(int line, Event* events, unsigned max_events) = 0;
    virtual int get_value(int line) = 0;  // 0/1, or -1 with errno
    virtual int set_value(int line, int value) = 0;
    virtual void release(int line) = 0;
};
// libgpiod, or nullptr when easecam was built without it (configure said so).
GpioSys* system_gpio();

struct GpioLineOptions {
    std::string chip = "gpiochip0";  // name, number or /dev path (gpiod_chip_open_lookup)
    unsigned offset = 0;
    bool active_low = true;          // a button to ground with the pull-up: pressed reads 0
    bool pull_up = true;
};

class GpioButton final : public Button {
public:
    static Expected<std::unique_ptr<GpioButton>> open(const GpioLineOptions& options, GpioSys& sys);
    ~GpioButton() override;
    std::string describe() const override;
    int wait_fd() const override { return fd_; }
    Expected<std::size_t> read_edges(int64_t now_ns, std::span<ButtonEdge> out) override;
    // The level when the line was requested (a button held down at start-up).
    bool pressed_at_open() const { return pressed_at_open_; }

private:
    GpioButton(GpioLineOptions options, GpioSys& sys) : options_(std::move(options)), sys_(sys) {}
    GpioLineOptions options_;
    GpioSys& sys_;
    int line_ = -1;
    int fd_ = -1;
    bool pressed_at_open_ = false;
};

class GpioLed final : public StatusLed {
public:
    static Expected<std::unique_ptr<GpioLed>> open(const GpioLineOptions& options, GpioSys& sys);
    ~GpioLed() override;
    std::string describe() const override;
    Status set(bool on) override;

private:
    GpioLed(GpioLineOptions options, GpioSys& sys) : options_(std::move(options)), sys_(sys) {}
    GpioLineOptions options_;
    GpioSys& sys_;
    int line_ = -1;
    bool on_ = false;
};

}  // namespace easecam::hal
