// A take's MANIFEST: the size and CRC-32 of each of its files, the take's own checksum
// (format in docs/take-store.md).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "easecam/common/expected.h"
#include "easecam/common/take_format.h"

namespace easecam::store {

struct ManifestEntry {
    std::string name;
    uint64_t size = 0;
    uint32_t crc32 = 0;
};

struct Manifest {
    TakeId id = 0;
    std::vector<ManifestEntry> files;  // sorted by name
    const ManifestEntry* find(std::string_view name) const;
};

std::string format_manifest(const Manifest& manifest);
Expected<Manifest> parse_manifest(std::string_view text, const std::string& where);
// Size and CRC-32 (IEEE 802.3, zlib's crc32) of a file.
Expected<ManifestEntry> checksum_file(const std::string& path, std::string_view name);

}  // namespace easecam::store
