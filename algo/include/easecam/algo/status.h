// Errors as values at algo/'s boundary: a code and a static message (no allocation).
#pragma once

namespace easecam::algo {

enum class StatusCode {
    kOk = 0,
    kInvalidArgument,   // a configuration value out of range
    kCapacityExceeded,  // larger than the compile-time capacities in capacity.h
    kNotReady,          // not enough frames or samples yet
    kNotFound,          // e.g. no gesture in a speed series
    kSourceFailed,      // a FrameSource could not deliver a frame
};

class Status {
public:
    constexpr Status() = default;
    constexpr Status(StatusCode code, const char* message) : code_(code), message_(message) {}
    // A factory, not a query (the query is is_ok() or the bool): easecam::Status::ok() asks, so a
    // factory of the same name let `if (!s.ok())` compile on an algo::Status and never fire.
    static constexpr Status success() { return {}; }

    constexpr bool is_ok() const { return code_ == StatusCode::kOk; }
    constexpr explicit operator bool() const { return is_ok(); }
    constexpr StatusCode code() const { return code_; }
    // Never null; a static string.
    constexpr const char* message() const { return message_; }

private:
    StatusCode code_ = StatusCode::kOk;
    const char* message_ = "ok";
};

}  // namespace easecam::algo
