#include "easecam/hal/button.h"

namespace easecam::hal {

void Debouncer::edge(const ButtonEdge& raw) {
    if (raw.pressed == raw_) return;  // a repeated level is no edge
    raw_ = raw.pressed;
    last_edge_ns_ = raw.timestamp_ns;
    if (!burst_ && raw_ != stable_) {
        burst_ = true;
        burst_start_ns_ = raw.timestamp_ns;
    }
}

bool Debouncer::poll(int64_t now_ns, ButtonEdge& out) {
    if (!burst_ || now_ns - last_edge_ns_ < settle_ns_) return false;
    burst_ = false;
    if (raw_ == stable_) return false;  // a glitch: the line came back
    stable_ = raw_;
    out = {stable_, burst_start_ns_};
    return true;
}

int64_t Debouncer::next_deadline_ns() const { return burst_ ? last_edge_ns_ + settle_ns_ : kNever; }

}  // namespace easecam::hal
