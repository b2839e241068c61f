#include "easecam/hal/button.h"

namespace easecam::hal {

void Debouncer::settle_burst() {
    burst_ = false;
    if (raw_ == stable_) return;  // a glitch: the line came back
    stable_ = raw_;
    if (queue_size_ == kQueue) {
        queue_head_ = (queue_head_ + 1) % kQueue;
        --queue_size_;
    }
    queue_[(queue_head_ + queue_size_) % kQueue] = {{stable_, burst_start_ns_}, last_edge_ns_ + settle_ns_};
    ++queue_size_;
}

void Debouncer::edge(const ButtonEdge& raw) {
    if (raw.pressed == raw_) return;  // a repeated level is no edge
    // The level before this edge held for the settle time: that burst is over, whenever it is read.
    if (burst_ && raw.timestamp_ns - last_edge_ns_ >= settle_ns_) settle_burst();
    raw_ = raw.pressed;
    last_edge_ns_ = raw.timestamp_ns;
    if (!burst_ && raw_ != stable_) {
        burst_ = true;
        burst_start_ns_ = raw.timestamp_ns;
    }
}

bool Debouncer::poll(int64_t now_ns, ButtonEdge& out) {
    if (burst_ && now_ns - last_edge_ns_ >= settle_ns_) settle_burst();
    if (queue_size_ == 0 || queue_[queue_head_].due_ns > now_ns) return false;
    out = queue_[queue_head_].edge;
    queue_head_ = (queue_head_ + 1) % kQueue;
    --queue_size_;
    return true;
}

int64_t Debouncer::next_deadline_ns() const {
    if (queue_size_ > 0) return queue_[queue_head_].due_ns;
    return burst_ ? last_edge_ns_ + settle_ns_ : kNever;
}

}  // namespace easecam::hal
