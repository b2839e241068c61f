// Bounds-checked little-endian cursors over caller-owned bytes: the only way the protocol code
// reads or writes a message, so no decoder can read past its buffer and no encoder can write
// past its own. Once a cursor fails it stays failed (check ok() once at the end). No allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace easecam::protocol {

class WireWriter {
public:
    explicit WireWriter(std::span<uint8_t> out) : out_(out) {}

    void u8(uint8_t v) { put(v, 1); }
    void u16(uint16_t v) { put(v, 2); }
    void u32(uint32_t v) { put(v, 4); }
    void u64(uint64_t v) { put(v, 8); }
    void i32(int32_t v) { put(static_cast<uint32_t>(v), 4); }
    void i64(int64_t v) { put(static_cast<uint64_t>(v), 8); }
    // A string: u8 length, then the bytes (no terminator). Longer than 255 bytes fails.
    void str(std::string_view s);
    void bytes(std::span<const uint8_t> b);
    // Writes `v` at an earlier position (a count known only after the items were written).
    void patch_u16(std::size_t at, uint16_t v);
    void patch_u8(std::size_t at, uint8_t v);

    void fail() { ok_ = false; }
    bool ok() const { return ok_; }
    std::size_t size() const { return pos_; }
    std::size_t room() const { return ok_ ? out_.size() - pos_ : 0; }
    // Undo everything written after `pos` (an item that did not fit) and clear the failure.
    void rollback(std::size_t pos);
    std::span<const uint8_t> written() const { return out_.first(pos_); }

private:
    void put(uint64_t v, std::size_t n);
    std::span<uint8_t> out_;
    std::size_t pos_ = 0;
    bool ok_ = true;
};

class WireReader {
public:
    explicit WireReader(std::span<const uint8_t> in) : in_(in) {}

    uint8_t u8() { return static_cast<uint8_t>(get(1)); }
    uint16_t u16() { return static_cast<uint16_t>(get(2)); }
    uint32_t u32() { return static_cast<uint32_t>(get(4)); }
    uint64_t u64() { return get(8); }
    int32_t i32() { return static_cast<int32_t>(static_cast<uint32_t>(get(4))); }
    int64_t i64() { return static_cast<int64_t>(get(8)); }
    // A view into the input; empty (and failed) when the length runs past the end.
    std::string_view str();
    std::span<const uint8_t> bytes(std::size_t n);

    bool ok() const { return ok_; }
    // True when everything was read and nothing is left over (a message's exact length).
    bool done() const { return ok_ && pos_ == in_.size(); }
    std::size_t remaining() const { return ok_ ? in_.size() - pos_ : 0; }
    void fail() { ok_ = false; }

private:
    uint64_t get(std::size_t n);
    std::span<const uint8_t> in_;
    std::size_t pos_ = 0;
    bool ok_ = true;
};

}  // namespace easecam::protocol
