#include "led_pattern.h"

namespace easecam::firmware {

namespace {

struct Phases {
    const int32_t* ms;  // alternating on, off, on, off ... durations
    int count;
    int cycles;         // times the list is played, 0: for ever
};

constexpr int32_t kBlinkMs[] = {125, 125};
constexpr int32_t kStoredMs[] = {80, 80, 80, 80, 80, 80};
constexpr int32_t kRejectedMs[] = {900, 100};
constexpr int32_t kNoGestureMs[] = {400, 300, 400, 300};
constexpr int32_t kCameraMs[] = {150, 150, 150, 1550};
constexpr int32_t kStorageMs[] = {150, 150, 150, 150, 150, 1250};
constexpr int32_t kConfigMs[] = {50, 50};

Phases phases(LedPattern p) {
    switch (p) {
        case LedPattern::kBlink: return {kBlinkMs, 2, 0};
        case LedPattern::kStored: return {kStoredMs, 6, 1};
        case LedPattern::kRejected: return {kRejectedMs, 2, 1};
        case LedPattern::kNoGesture: return {kNoGestureMs, 4, 1};
        case LedPattern::kErrorCamera: return {kCameraMs, 4, 0};
        case LedPattern::kErrorStorage: return {kStorageMs, 6, 0};
        case LedPattern::kErrorConfig: return {kConfigMs, 2, 0};
        case LedPattern::kSettingsFallback: return {kConfigMs, 2, 30};
        case LedPattern::kOff:
        case LedPattern::kOn: break;
    }
    return {nullptr, 0, 0};
}

}  // namespace

const char* led_pattern_name(LedPattern p) {
    switch (p) {
        case LedPattern::kOff: return "off";
        case LedPattern::kOn: return "on";
        case LedPattern::kBlink: return "blink";
        case LedPattern::kStored: return "stored";
        case LedPattern::kRejected: return "rejected";
        case LedPattern::kNoGesture: return "no-gesture";
        case LedPattern::kErrorCamera: return "error-camera";
        case LedPattern::kErrorStorage: return "error-storage";
        case LedPattern::kErrorConfig: return "error-config";
        case LedPattern::kSettingsFallback: return "settings-fallback";
    }
    return "?";
}

bool LedDriver::level_at(LedPattern pattern, int64_t t_ns, int64_t& until_ns) {
    if (pattern == LedPattern::kOff || pattern == LedPattern::kOn) {
        until_ns = hal::kNever;
        return pattern == LedPattern::kOn;
    }
    const Phases ph = phases(pattern);
    int64_t cycle = 0;
    for (int i = 0; i < ph.count; ++i) cycle += int64_t{ph.ms[i]} * hal::kNsPerMs;
    if (ph.cycles > 0 && t_ns >= cycle * ph.cycles) {
        until_ns = hal::kNever;
        return false;
    }
    const int64_t base = t_ns / cycle * cycle;
    int64_t at = base;
    for (int i = 0; i < ph.count; ++i) {
        at += int64_t{ph.ms[i]} * hal::kNsPerMs;
        if (t_ns < at) {
            until_ns = at;
            return i % 2 == 0;
        }
    }
    until_ns = hal::kNever;
    return false;
}

void LedDriver::set(LedPattern pattern, int64_t now_ns) {
    if (pattern == pattern_ && applied_) return;
    pattern_ = pattern;
    start_ = now_ns;
    applied_ = false;
    update(now_ns);
}

int64_t LedDriver::update(int64_t now_ns) {
    if (applied_ && now_ns < next_) return next_;
    int64_t until = 0;
    const bool level = level_at(pattern_, now_ns - start_, until);
    next_ = until == hal::kNever ? hal::kNever : start_ + until;
    if (!applied_ || level != on_) {
        on_ = level;
        if (led_) (void)led_->set(level);
    }
    applied_ = true;
    return next_;
}

}  // namespace easecam::firmware
