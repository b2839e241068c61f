// Files for the fuzz targets: the parsers under test read paths, so each input is written to a
// scratch folder created once per process (in /dev/shm where
// writable, else $TMPDIR; removed at exit).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace easecam::fuzz {

// The process's scratch folder.
const std::string& scratch_dir();
// Writes `bytes` to scratch_dir()/name (replacing it) and returns the path.
std::string put_file(std::string_view name, std::string_view bytes);
inline std::string_view as_text(const uint8_t* data, std::size_t size) {
    return {reinterpret_cast<const char*>(data), size};
}

}  // namespace easecam::fuzz
