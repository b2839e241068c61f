#include "protocol/memory_link.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace easecam::test {

MemoryLink::MemoryLink(ByteFaults faults, uint32_t seed) : faults_(faults), rng_(seed) {}

bool MemoryLink::Sink::write(std::span<const uint8_t> bytes) {
    MemoryLink& l = link_;
    if (l.cut_) return false;
    std::string_view view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    if (view.size() >= l.cut_budget_) {
        view = view.substr(0, l.cut_budget_);
        l.cut_budget_ = 0;
        l.cut_ = true;
    } else if (l.cut_budget_ != UINT64_MAX) {
        l.cut_budget_ -= view.size();
    }
    apply_faults(view, l.faults_, l.rng_, l.inbound_, l.counts_);
    return !l.cut_;
}

Expected<std::size_t> MemoryLink::read(std::span<uint8_t> buf, int timeout_ms) {
    if (inbound_.empty()) {
        if (cut_) return make_error("lost the link on " + name_ + ": cut");
        // Everything the device will say was said during write(): waiting longer changes nothing.
        std::this_thread::sleep_for(std::chrono::milliseconds(std::max(timeout_ms, 0)));
        return std::size_t{0};
    }
    const std::size_t n = std::min(buf.size(), inbound_.size());
    std::copy_n(inbound_.begin(), n, buf.begin());
    inbound_.erase(0, n);
    return n;
}

Status MemoryLink::write(std::span<const uint8_t> bytes) {
    if (cut_) return make_error("cannot write to " + name_ + ": cut");
    std::string damaged;
    apply_faults({reinterpret_cast<const char*>(bytes.data()), bytes.size()}, faults_, rng_, damaged, counts_);
    now_ms += 1;
    if (server_)
        server_->on_bytes({reinterpret_cast<const uint8_t*>(damaged.data()), damaged.size()}, now_ms);
    return {};
}

}  // namespace easecam::test
