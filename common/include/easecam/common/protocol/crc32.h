// CRC-32 of every link frame and of every take file the link reports: CRC-32/ISO-HDLC (the
// zlib/Ethernet CRC): polynomial 0x04C11DB7 reflected (0xEDB88320), init and final XOR
// 0xFFFFFFFF. Check value: crc32("123456789") = 0xCBF43926. Table-driven, no allocation.
#pragma once

#include <cstdint>
#include <span>

namespace easecam::protocol {

// Incremental like zlib's crc32(): crc32(b, crc32(a)) == crc32(a followed by b).
uint32_t crc32(std::span<const uint8_t> bytes, uint32_t previous = 0);

}  // namespace easecam::protocol
