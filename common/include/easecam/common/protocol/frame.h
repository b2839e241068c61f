// Link frames (docs/protocol.md, "Frames"): a body of
//   type u8 | flags u8 | request id u16 | payload (0..kMaxPayloadBytes) | CRC-32 u32
// (little-endian; CRC-32/ISO-HDLC over everything before it), COBS-encoded and sent as
//   0x00 | COBS(body) | 0x00.
// The leading 0x00 closes any garbage the receiver holds, so a damaged byte costs only the
// frame it is in. Both sides refuse bodies over kMaxBodyBytes. No allocation: the receiver owns
// one fixed buffer, the encoder writes into the caller's.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "easecam/common/protocol/cobs.h"

namespace easecam::protocol {

inline constexpr std::size_t kHeaderBytes = 4;
inline constexpr std::size_t kCrcBytes = 4;
inline constexpr std::size_t kMaxBodyBytes = 4096;
inline constexpr std::size_t kMaxPayloadBytes = kMaxBodyBytes - kHeaderBytes - kCrcBytes;
inline constexpr std::size_t kMaxWireBytes = cobs_max_encoded(kMaxBodyBytes) + 2;

struct Frame {
    uint8_t type = 0;
    uint8_t flags = 0;
    uint16_t request_id = 0;
    std::span<const uint8_t> payload;  // view, valid until the receiver is fed again
};

// Writes one complete wire frame (delimiters included) into `wire`. Returns its length, or 0
// when the payload is over kMaxPayloadBytes or `wire` is too small.
std::size_t encode_frame(uint8_t type, uint16_t request_id, std::span<const uint8_t> payload,
                         std::span<uint8_t> wire, uint8_t flags = 0);

enum class FrameError : uint8_t {
    kNone,
    kOversize,   // more than kMaxWireBytes before the delimiter
    kBadCobs,    // a 0x00 where COBS allows none, or a code byte pointing past the end
    kTooShort,   // fewer than header + CRC bytes
    kBadCrc,     // CRC-32 mismatch
};
const char* frame_error_text(FrameError e);

// Counters of damaged input (the device reports its own in INFO: link_frames_ok/_bad).
struct FrameStats {
    uint32_t frames = 0;
    uint32_t oversize = 0;
    uint32_t bad_cobs = 0;
    uint32_t too_short = 0;
    uint32_t bad_crc = 0;
    uint32_t errors() const { return oversize + bad_cobs + too_short + bad_crc; }
};

// Splits a byte stream into frames. feed() calls `on_frame(const Frame&)` for every good frame
// and `on_error(FrameError)` for every damaged one; a Frame's payload lives in this object's
// buffer until the next feed().
class FrameReceiver {
public:
    template <class OnFrame, class OnError>
    void feed(std::span<const uint8_t> bytes, OnFrame&& on_frame, OnError&& on_error) {
        for (uint8_t b : bytes) {
            if (b != 0) {
                if (len_ < buf_.size()) buf_[len_++] = b;
                else overflow_ = true;
                continue;
            }
            Frame frame;
            const FrameError e = finish(frame);
            if (e == FrameError::kNone) {
                if (frame_ready_) on_frame(static_cast<const Frame&>(frame));
            } else {
                on_error(e);
            }
        }
    }
    const FrameStats& stats() const { return stats_; }
    // Forget a partly received frame (after the line was reopened).
    void reset() { len_ = 0; overflow_ = false; }

private:
    FrameError finish(Frame& frame);
    std::array<uint8_t, kMaxWireBytes> buf_{};
    std::size_t len_ = 0;
    bool overflow_ = false;
    bool frame_ready_ = false;
    FrameStats stats_;
};

}  // namespace easecam::protocol
