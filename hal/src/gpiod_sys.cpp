// GpioSys on libgpiod 1.6 (Debian bookworm). Built only when libgpiod was found.
#include "easecam/hal/gpio.h"

#if EASECAM_HAVE_GPIOD

#include <gpiod.h>

#include <cerrno>
#include <vector>

namespace easecam::hal {

namespace {

class LibGpiod final : public GpioSys {
public:
    ~LibGpiod() override {
        for (Slot& s : slots_) close(s);
    }
    int request_input(const std::string& chip, unsigned offset, const char* consumer, bool pull_up,
                      bool active_low) override {
        int flags = 0;
        if (pull_up) flags |= GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP;
        if (active_low) flags |= GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW;
        return request(chip, offset, [&](gpiod_line* l) {
            return gpiod_line_request_both_edges_events_flags(l, consumer, flags);
        });
    }
    int request_output(const std::string& chip, unsigned offset, const char* consumer, bool active_low,
                       int initial) override {
        const int flags = active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
        return request(chip, offset, [&](gpiod_line* l) {
            return gpiod_line_request_output_flags(l, consumer, flags, initial);
        });
    }
    int event_fd(int line) override { return valid(line) ? gpiod_line_event_get_fd(slots_[line].line) : -1; }
    int read_events(int line, Event* events, unsigned max_events) override {
        if (!valid(line)) return errno = EBADF, -1;
        gpiod_line_event raw[16];
        if (max_events > 16) max_events = 16;
        const int n = gpiod_line_event_read_multiple(slots_[line].line, raw, max_events);
        for (int i = 0; i < n; ++i)
            events[i] = {raw[i].event_type == GPIOD_LINE_EVENT_RISING_EDGE,
                         static_cast<int64_t>(raw[i].ts.tv_sec) * 1000000000 + raw[i].ts.tv_nsec};
        return n;
    }
    int get_value(int line) override { return valid(line) ? gpiod_line_get_value(slots_[line].line) : -1; }
    int set_value(int line, int value) override {
        return valid(line) ? gpiod_line_set_value(slots_[line].line, value) : -1;
    }
    void release(int line) override {
        if (valid(line)) close(slots_[line]);
    }

private:
    struct Slot {
        gpiod_chip* chip = nullptr;
        gpiod_line* line = nullptr;
    };
    static void close(Slot& s) {
        if (s.line) gpiod_line_release(s.line);
        if (s.chip) gpiod_chip_close(s.chip);
        s = {};
    }
    bool valid(int line) const {
        return line >= 0 && static_cast<std::size_t>(line) < slots_.size() && slots_[line].line;
    }
    template <class Request>
    int request(const std::string& chip_name, unsigned offset, Request&& req) {
        Slot s;
        s.chip = gpiod_chip_open_lookup(chip_name.c_str());
        if (!s.chip) return -1;
        s.line = gpiod_chip_get_line(s.chip, offset);
        if (!s.line || req(s.line) != 0) {
            const int e = errno;
            gpiod_chip_close(s.chip);
            errno = e;
            return -1;
        }
        slots_.push_back(s);
        return static_cast<int>(slots_.size() - 1);
    }
    std::vector<Slot> slots_;
};

}  // namespace

GpioSys* system_gpio() {
    static LibGpiod sys;
    return &sys;
}

}  // namespace easecam::hal

#else

namespace easecam::hal {
GpioSys* system_gpio() { return nullptr; }
}  // namespace easecam::hal

#endif
