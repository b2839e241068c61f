// The libgpiod button and LED against a fake GpioSys (request flags, edge mapping, errors), and
// the debouncer with bouncing edges.
#include <cerrno>
#include <string>
#include <vector>

#include "easecam/hal/gpio.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::hal;

namespace {

class FakeGpio final : public GpioSys {
public:
    struct Line {
        std::string chip;
        unsigned offset = 0;
        bool input = false, pull_up = false, active_low = false;
        int value = 0;
        bool released = false;
    };
    std::vector<Line> lines;
    std::vector<Event> events;
    int request_errno = 0;
    int read_errno = 0;

    int request_input(const std::string& chip, unsigned offset, const char*, bool pull_up, bool active_low) override {
        if (request_errno) return errno = request_errno, -1;
        lines.push_back({chip, offset, true, pull_up, active_low, 0, false});
        return static_cast<int>(lines.size() - 1);
    }
    int request_output(const std::string& chip, unsigned offset, const char*, bool active_low, int initial) override {
        if (request_errno) return errno = request_errno, -1;
        lines.push_back({chip, offset, false, false, active_low, initial, false});
        return static_cast<int>(lines.size() - 1);
    }
    int event_fd(int) override { return 17; }
    int read_events(int, Event* out, unsigned max) override {
        if (read_errno) return errno = read_errno, -1;
        unsigned n = 0;
        while (n < max && !events.empty()) {
            out[n++] = events.front();
            events.erase(events.begin());
        }
        return static_cast<int>(n);
    }
    int get_value(int line) override { return lines[static_cast<std::size_t>(line)].value; }
    int set_value(int line, int value) override {
        lines[static_cast<std::size_t>(line)].value = value;
        return 0;
    }
    void release(int line) override { lines[static_cast<std::size_t>(line)].released = true; }
};

}  // namespace

TEST_GROUP(Gpio) {
    FakeGpio gpio;
};

TEST(Gpio, ButtonRequestsPullUpActiveLowBothEdges) {
    auto b = GpioButton::open({"gpiochip2", 17, true, true}, gpio);
    CHECK_TRUE(b.ok());
    CHECK_EQUAL(1u, gpio.lines.size());
    CHECK_TRUE(gpio.lines[0].input);
    CHECK_TRUE(gpio.lines[0].pull_up);
    CHECK_TRUE(gpio.lines[0].active_low);
    CHECK_EQUAL(17u, gpio.lines[0].offset);
    CHECK_EQUAL(17, (*b)->wait_fd());
    STRCMP_EQUAL("gpio:gpiochip2:17", (*b)->describe().c_str());
    gpio.events = {{true, 1000}, {false, 5000}};
    ButtonEdge edges[4];
    auto n = (*b)->read_edges(0, edges);
    CHECK_EQUAL(2u, n.value());
    CHECK_TRUE(edges[0].pressed);
    CHECK_EQUAL(1000, edges[0].timestamp_ns);
    CHECK_FALSE(edges[1].pressed);
    b->reset();
    CHECK_TRUE(gpio.lines[0].released);
}

TEST(Gpio, ErrorsNameTheLine) {
    gpio.request_errno = EBUSY;
    auto b = GpioButton::open({"gpiochip0", 4, true, true}, gpio);
    CHECK_FALSE(b.ok());
    CHECK(b.error().message.find("gpiochip0:4") != std::string::npos);
    CHECK(b.error().message.find("busy") != std::string::npos);
    gpio.request_errno = 0;
    auto ok = GpioButton::open({"gpiochip0", 4, true, true}, gpio);
    gpio.read_errno = EIO;
    ButtonEdge edges[2];
    CHECK_FALSE((*ok)->read_edges(0, edges).ok());
    gpio.read_errno = EAGAIN;
    CHECK_EQUAL(0u, (*ok)->read_edges(0, edges).value());
}

TEST(Gpio, LedSetsTheLineAndSwitchesOffOnExit) {
    {
        auto led = GpioLed::open({"gpiochip0", 27, false, false}, gpio);
        CHECK_TRUE(led.ok());
        CHECK_FALSE(gpio.lines[0].input);
        CHECK((*led)->set(true).ok());
        CHECK_EQUAL(1, gpio.lines[0].value);
        CHECK((*led)->set(false).ok());
        CHECK_EQUAL(0, gpio.lines[0].value);
        CHECK((*led)->set(true).ok());
    }
    CHECK_EQUAL(0, gpio.lines[0].value);
    CHECK_TRUE(gpio.lines[0].released);
}

TEST(Gpio, SystemBackendIsBuiltWhenLibgpiodIs) {
#if EASECAM_HAVE_GPIOD
    CHECK(system_gpio() != nullptr);
    errno = 0;
    // No such chip here: a clean error, never a crash.
    auto b = GpioButton::open({"easecam-no-such-chip", 0, true, true}, *system_gpio());
    CHECK_FALSE(b.ok());
    CHECK(b.error().message.find("easecam-no-such-chip:0") != std::string::npos);
#else
    UT_PRINT("SKIPPED: built without libgpiod (libgpiod-dev missing)");
    CHECK(system_gpio() == nullptr);
#endif
}

TEST_GROUP(Debounce){};

static std::vector<ButtonEdge> debounce_all(Debouncer& d, const std::vector<ButtonEdge>& raw, int64_t until_ns) {
    std::vector<ButtonEdge> out;
    std::size_t i = 0;
    for (int64_t t = 0; t <= until_ns; t += 100000) {  // 0.1 ms ticks
        while (i < raw.size() && raw[i].timestamp_ns <= t) d.edge(raw[i++]);
        ButtonEdge e;
        while (d.poll(t, e)) out.push_back(e);
    }
    return out;
}

TEST(Debounce, BouncingPressAndReleaseGiveOneEventEach) {
    Debouncer d(20 * kNsPerMs);
    const int64_t ms = kNsPerMs;
    // Press at 100 ms bouncing for 3 ms, release at 400 ms bouncing for 5 ms.
    std::vector<ButtonEdge> raw = {{true, 100 * ms},  {false, 100 * ms + 300000}, {true, 101 * ms},
                                   {false, 102 * ms}, {true, 103 * ms},           {false, 400 * ms},
                                   {true, 401 * ms},  {false, 402 * ms},          {true, 404 * ms},
                                   {false, 405 * ms}};
    auto out = debounce_all(d, raw, 600 * ms);
    CHECK_EQUAL(2u, out.size());
    CHECK_TRUE(out[0].pressed);
    CHECK_EQUAL(100 * ms, out[0].timestamp_ns);  // when the finger moved, not when it settled
    CHECK_FALSE(out[1].pressed);
    CHECK_EQUAL(400 * ms, out[1].timestamp_ns);
    CHECK_FALSE(d.pressed());
    CHECK_EQUAL(kNever, d.next_deadline_ns());
}

TEST(Debounce, GlitchIsDropped) {
    Debouncer d(20 * kNsPerMs);
    auto out = debounce_all(d, {{true, kNsPerMs}, {false, 2 * kNsPerMs}}, 100 * kNsPerMs);
    CHECK_EQUAL(0u, out.size());
    CHECK_FALSE(d.pressed());
}

TEST(Debounce, DeadlineIsSettleAfterTheLastEdge) {
    Debouncer d(20 * kNsPerMs);
    d.edge({true, 5 * kNsPerMs});
    d.edge({false, 7 * kNsPerMs});
    d.edge({true, 9 * kNsPerMs});
    CHECK_EQUAL(29 * kNsPerMs, d.next_deadline_ns());
    ButtonEdge e;
    CHECK_FALSE(d.poll(28 * kNsPerMs, e));
    CHECK_TRUE(d.poll(29 * kNsPerMs, e));
    CHECK_EQUAL(5 * kNsPerMs, e.timestamp_ns);
}

// A whole click that waited in the kernel's queue while the daemon was busy (a slow frame) is
// read at once, long after it happened: it is still a press and a release, with their times.
TEST(Debounce, ClickReadLateInOneBatchIsAPressAndARelease) {
    Debouncer d(20 * kNsPerMs);
    const int64_t ms = kNsPerMs;
    d.edge({true, 1000 * ms});
    d.edge({false, 1001 * ms});  // contact bounce
    d.edge({true, 1002 * ms});
    d.edge({false, 1400 * ms});  // released 400 ms later
    ButtonEdge e;
    CHECK_TRUE(d.poll(1900 * ms, e));  // read half a second after the release
    CHECK_TRUE(e.pressed);
    CHECK_EQUAL(1000 * ms, e.timestamp_ns);
    CHECK_TRUE(d.poll(1900 * ms, e));
    CHECK_FALSE(e.pressed);
    CHECK_EQUAL(1400 * ms, e.timestamp_ns);
    CHECK_FALSE(d.poll(1900 * ms, e));
    CHECK_EQUAL(kNever, d.next_deadline_ns());
}

// Read late, a settled change still becomes due when it was certain, not before.
TEST(Debounce, SettledChangeIsDueSettleAfterItsLastEdge) {
    Debouncer d(20 * kNsPerMs);
    const int64_t ms = kNsPerMs;
    d.edge({true, 100 * ms});
    d.edge({false, 150 * ms});
    CHECK_EQUAL(120 * ms, d.next_deadline_ns());
    ButtonEdge e;
    CHECK_FALSE(d.poll(119 * ms, e));
    CHECK_TRUE(d.poll(120 * ms, e));
    CHECK_TRUE(e.pressed);
    CHECK_EQUAL(170 * ms, d.next_deadline_ns());
    CHECK_FALSE(d.poll(169 * ms, e));
    CHECK_TRUE(d.poll(170 * ms, e));
    CHECK_FALSE(e.pressed);
}

// Many clicks in one batch: every one of them, in order.
TEST(Debounce, ManyLateClicksKeepTheirOrder) {
    Debouncer d(20 * kNsPerMs);
    const int64_t ms = kNsPerMs;
    for (int i = 0; i < 5; ++i) {
        d.edge({true, (100 + 200 * i) * ms});
        d.edge({false, (200 + 200 * i) * ms});
    }
    ButtonEdge e;
    for (int i = 0; i < 5; ++i) {
        CHECK_TRUE(d.poll(5000 * ms, e));
        CHECK_TRUE(e.pressed);
        CHECK_EQUAL((100 + 200 * i) * ms, e.timestamp_ns);
        CHECK_TRUE(d.poll(5000 * ms, e));
        CHECK_FALSE(e.pressed);
        CHECK_EQUAL((200 + 200 * i) * ms, e.timestamp_ns);
    }
    CHECK_FALSE(d.poll(5000 * ms, e));
}
