// Consistent Overhead Byte Stuffing (Cheshire & Baker, 1999): removes every 0x00 from a frame
// so that 0x00 can delimit frames on the byte stream. A damaged byte costs only the frame it is
// in: the receiver always resynchronises at the next 0x00. Overhead: one byte per 254 bytes of
// input, plus one. Bounds-checked, no allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace easecam::protocol {

// Largest encoding of `n` input bytes (without the 0x00 delimiter).
constexpr std::size_t cobs_max_encoded(std::size_t n) { return n + n / 254 + 1; }

// Encodes `in` into `out`. Returns the encoded length, or 0 when `out` is too small (an
// encoding is never empty).
std::size_t cobs_encode(std::span<const uint8_t> in, std::span<uint8_t> out);

// Decodes `in` (one frame, delimiter removed) into `out`; `out` may alias `in` (decoding in
// place is safe: the output never overtakes the input). Returns false on a 0x00 inside the
// frame, a code byte that points past the end, or an `out` too small.
bool cobs_decode(std::span<const uint8_t> in, std::span<uint8_t> out, std::size_t& out_len);

}  // namespace easecam::protocol
