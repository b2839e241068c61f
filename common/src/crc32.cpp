#include "easecam/common/crc32.h"

#include <zlib.h>

#include <algorithm>

namespace easecam {

uint32_t crc32(std::span<const uint8_t> bytes, uint32_t previous) {
    uLong c = previous;
    const Bytef* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {  // zlib takes uInt lengths
        const uInt n = static_cast<uInt>(std::min<std::size_t>(left, 1u << 30));
        c = ::crc32(c, p, n);
        p += n;
        left -= n;
    }
    return static_cast<uint32_t>(c);
}

uint32_t crc32(std::string_view bytes, uint32_t previous) {
    return crc32({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, previous);
}

}  // namespace easecam
