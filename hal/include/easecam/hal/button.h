// Push button: raw press/release edges with timestamps. Backends: libgpiod (a GPIO line) and a
// scripted timeline (simulation). Contact bounce is removed by hal::Debouncer, for every backend.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "easecam/common/expected.h"
#include "easecam/hal/clock.h"

namespace easecam::hal {

struct ButtonEdge {
    bool pressed = false;
    int64_t timestamp_ns = 0;
};

class Button {
public:
    virtual ~Button() = default;
    virtual std::string describe() const = 0;
    // Readable when edges may be waiting (-1: none to poll).
    virtual int wait_fd() const { return -1; }
    // The time of the next scheduled edge (scripted backends), else kNever.
    virtual int64_t next_due_ns() const { return kNever; }
    // Edges that happened up to `now_ns`, oldest first; returns how many were written.
    virtual Expected<std::size_t> read_edges(int64_t now_ns, std::span<ButtonEdge> out) = 0;

    // Edges on a timeline of the backend's own (a script): read at every step of the clock,
    // not only when wait_fd() turns readable between frames.
    virtual bool on_timeline() const { return false; }
    // Each camera frame's capture time and the frame period: a timeline counted in frames
    // (a script's `f45`) is placed from the first one.
    virtual void on_frame(int64_t /*timestamp_ns*/, int64_t /*frame_period_ns*/) {}
    // Nothing more is scheduled to come by itself (a script played to its end, or never
    // started because no frame came). A physical button has no schedule.
    virtual bool schedule_done() const { return true; }
};

// Integrating debouncer: a change of level counts once the raw line has been quiet for
// `settle_ns`; the event carries the time of the first edge of the burst (when the finger
// moved), and glitches that return to the stable level are dropped.
//
// Decisions follow the edges' own timestamps, not the time they are read: a whole click that
// waited in the kernel's event queue while the daemon was busy (a slow frame) still gives a
// press and a release, not a "glitch". Such settled changes wait in a small fixed queue
// (no heap) until poll() hands them out.
class Debouncer {
public:
    explicit Debouncer(int64_t settle_ns) : settle_ns_(settle_ns) {}
    void edge(const ButtonEdge& raw);
    // A stable change that is due by `now_ns`, if any (oldest first).
    bool poll(int64_t now_ns, ButtonEdge& out);
    int64_t next_deadline_ns() const;
    // The level decided so far (changes may still wait to be handed out by poll()).
    bool pressed() const { return stable_; }
    int64_t settle_ns() const { return settle_ns_; }

private:
    struct Settled {
        ButtonEdge edge;
        int64_t due_ns = 0;  // when it became certain: its last raw edge + settle
    };
    static constexpr std::size_t kQueue = 32;  // full: the oldest change is dropped
    void settle_burst();

    int64_t settle_ns_;
    bool stable_ = false;
    bool raw_ = false;
    bool burst_ = false;
    int64_t burst_start_ns_ = 0;
    int64_t last_edge_ns_ = 0;
    std::array<Settled, kQueue> queue_{};
    std::size_t queue_head_ = 0;
    std::size_t queue_size_ = 0;
};

}  // namespace easecam::hal
