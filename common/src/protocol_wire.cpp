#include "easecam/common/protocol/wire.h"

#include <cstring>

namespace easecam::protocol {

void WireWriter::put(uint64_t v, std::size_t n) {
    if (!ok_ || out_.size() - pos_ < n) {
        ok_ = false;
        return;
    }
    for (std::size_t k = 0; k < n; ++k) out_[pos_++] = static_cast<uint8_t>(v >> (8 * k));
}

void WireWriter::str(std::string_view s) {
    if (s.size() > 255) {
        ok_ = false;
        return;
    }
    u8(static_cast<uint8_t>(s.size()));
    bytes({reinterpret_cast<const uint8_t*>(s.data()), s.size()});
}

void WireWriter::bytes(std::span<const uint8_t> b) {
    if (!ok_ || out_.size() - pos_ < b.size()) {
        ok_ = false;
        return;
    }
    if (!b.empty()) std::memmove(out_.data() + pos_, b.data(), b.size());
    pos_ += b.size();
}

void WireWriter::patch_u16(std::size_t at, uint16_t v) {
    if (at + 2 > pos_) {
        ok_ = false;
        return;
    }
    out_[at] = static_cast<uint8_t>(v);
    out_[at + 1] = static_cast<uint8_t>(v >> 8);
}

void WireWriter::patch_u8(std::size_t at, uint8_t v) {
    if (at + 1 > pos_) {
        ok_ = false;
        return;
    }
    out_[at] = v;
}

void WireWriter::rollback(std::size_t pos) {
    if (pos <= pos_) pos_ = pos;
    ok_ = true;
}

uint64_t WireReader::get(std::size_t n) {
    if (!ok_ || in_.size() - pos_ < n) {
        ok_ = false;
        return 0;
    }
    uint64_t v = 0;
    for (std::size_t k = 0; k < n; ++k) v |= static_cast<uint64_t>(in_[pos_++]) << (8 * k);
    return v;
}

std::string_view WireReader::str() {
    const std::size_t n = u8();
    auto b = bytes(n);
    if (!ok_) return {};
    return {reinterpret_cast<const char*>(b.data()), b.size()};
}

std::span<const uint8_t> WireReader::bytes(std::size_t n) {
    if (!ok_ || in_.size() - pos_ < n) {
        ok_ = false;
        return {};
    }
    auto b = in_.subspan(pos_, n);
    pos_ += n;
    return b;
}

}  // namespace easecam::protocol
