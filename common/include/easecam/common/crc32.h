// The one CRC-32 of easecam: every link frame (docs/protocol.md), every take file the MANIFEST
// and the link report (docs/take-store.md), and the manifest's own end line. CRC-32/ISO-HDLC,
// zlib's and Ethernet's: polynomial 0x04C11DB7 reflected (0xEDB88320), init and final XOR
// 0xFFFFFFFF; crc32("123456789") = 0xCBF43926. zlib's implementation; no allocation.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace easecam {

// Incremental like zlib's crc32(): crc32(b, crc32(a)) == crc32(a followed by b).
uint32_t crc32(std::span<const uint8_t> bytes, uint32_t previous = 0);
uint32_t crc32(std::string_view bytes, uint32_t previous = 0);

}  // namespace easecam
