#include "easecam/common/protocol/cobs.h"

namespace easecam::protocol {

std::size_t cobs_encode(std::span<const uint8_t> in, std::span<uint8_t> out) {
    if (out.empty()) return 0;
    std::size_t code_pos = 0;  // where the current block's code byte goes
    std::size_t o = 1;
    uint8_t code = 1;          // 1 + bytes in the current block
    for (std::size_t i = 0; i < in.size(); ++i) {
        const uint8_t b = in[i];
        if (b != 0) {
            if (o >= out.size()) return 0;
            out[o++] = b;
            ++code;
            // A full block of 254 non-zero bytes carries no implied zero; the next block
            // opens only if input remains (the canonical encoding).
            if (code != 0xFF || i + 1 == in.size()) continue;
        }
        out[code_pos] = code;
        if (o >= out.size()) return 0;
        code_pos = o++;
        code = 1;
    }
    out[code_pos] = code;
    return o;
}

bool cobs_decode(std::span<const uint8_t> in, std::span<uint8_t> out, std::size_t& out_len) {
    std::size_t i = 0;
    std::size_t o = 0;
    const std::size_t n = in.size();
    while (i < n) {
        const uint8_t code = in[i++];
        if (code == 0) return false;
        const std::size_t run = code - 1u;
        if (run > n - i) return false;
        if (run > out.size() - o) return false;
        for (std::size_t k = 0; k < run; ++k) {
            const uint8_t b = in[i++];
            if (b == 0) return false;
            out[o++] = b;
        }
        if (code != 0xFF && i < n) {
            if (o >= out.size()) return false;
            out[o++] = 0;
        }
    }
    out_len = o;
    return true;
}

}  // namespace easecam::protocol
