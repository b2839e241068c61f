#include "easecam/common/protocol/frame.h"

#include "easecam/common/protocol/crc32.h"
#include "easecam/common/protocol/wire.h"

namespace easecam::protocol {

std::size_t encode_frame(uint8_t type, uint16_t request_id, std::span<const uint8_t> payload,
                         std::span<uint8_t> wire, uint8_t flags) {
    if (payload.size() > kMaxPayloadBytes) return 0;
    // The body is assembled on the stack (no heap), then COBS-encoded into `wire`.
    std::array<uint8_t, kMaxBodyBytes> body;
    WireWriter w(body);
    w.u8(type);
    w.u8(flags);
    w.u16(request_id);
    w.bytes(payload);
    w.u32(crc32(w.written()));
    if (!w.ok() || wire.size() < 2) return 0;
    wire[0] = 0;
    const std::size_t n = cobs_encode(w.written(), wire.subspan(1, wire.size() - 2));
    if (n == 0) return 0;
    wire[n + 1] = 0;
    return n + 2;
}

const char* frame_error_text(FrameError e) {
    switch (e) {
        case FrameError::kNone: return "no error";
        case FrameError::kOversize: return "frame longer than the maximum";
        case FrameError::kBadCobs: return "bad COBS encoding";
        case FrameError::kTooShort: return "frame shorter than header and CRC";
        case FrameError::kBadCrc: return "CRC-32 mismatch";
    }
    return "unknown frame error";
}

FrameError FrameReceiver::finish(Frame& frame) {
    frame_ready_ = false;
    const std::size_t n = len_;
    const bool overflow = overflow_;
    len_ = 0;
    overflow_ = false;
    if (overflow) {
        ++stats_.oversize;
        return FrameError::kOversize;
    }
    if (n == 0) return FrameError::kNone;  // idle delimiter between frames
    std::size_t body_len = 0;
    std::span<uint8_t> raw(buf_.data(), n);
    if (!cobs_decode(raw, raw, body_len)) {
        ++stats_.bad_cobs;
        return FrameError::kBadCobs;
    }
    if (body_len < kHeaderBytes + kCrcBytes) {
        ++stats_.too_short;
        return FrameError::kTooShort;
    }
    if (body_len > kMaxBodyBytes) {
        ++stats_.oversize;
        return FrameError::kOversize;
    }
    std::span<const uint8_t> body(buf_.data(), body_len);
    WireReader crc_reader(body.last(kCrcBytes));
    if (crc32(body.first(body_len - kCrcBytes)) != crc_reader.u32()) {
        ++stats_.bad_crc;
        return FrameError::kBadCrc;
    }
    WireReader r(body);
    frame.type = r.u8();
    frame.flags = r.u8();
    frame.request_id = r.u16();
    frame.payload = body.subspan(kHeaderBytes, body_len - kHeaderBytes - kCrcBytes);
    frame_ready_ = true;
    ++stats_.frames;
    return FrameError::kNone;
}

}  // namespace easecam::protocol
