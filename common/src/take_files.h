// File helpers shared by the take store's parts (take_manifest.cpp, take_store.cpp,
// take_writer.cpp): paths, folder walks, sizes and the small parsers of the store's text files.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "easecam/common/expected.h"
#include "easecam/common/take_manifest.h"

namespace easecam::store::detail {

std::string join(const std::string& dir, std::string_view name);
Status remove_tree(const std::string& path);
// Names in a directory (no "." or ".."), sorted; a missing directory is empty.
std::vector<std::string> dir_names(const std::string& dir);
// Bytes of a file, or of every file under a folder; 0 when absent.
uint64_t path_bytes(const std::string& path);
bool path_exists(const std::string& path);
std::string hex32(uint32_t v);
std::string megabytes(uint64_t bytes);
bool parse_u64(std::string_view s, uint64_t& out);
std::vector<std::string_view> split_words(std::string_view line);
// Reads the MANIFEST of a take folder (take_manifest.cpp).
Expected<Manifest> load_manifest(const std::string& dir);

}  // namespace easecam::store::detail
