// The names and limits of the take store's on-disk format (docs/take-store.md), shared by the
// take's JSON (analysis_json.h), its MANIFEST (take_manifest.h), the store and the writer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace easecam::store {

inline constexpr int kFormatVersion = 1;
inline constexpr std::string_view kFramesFile = "frames.y4m";
inline constexpr std::string_view kAnalysisFile = "analysis.json";
inline constexpr std::string_view kManifestFile = "MANIFEST";

using TakeId = uint32_t;

// The most a MANIFEST (a line per file) and an analysis.json (tens of bytes per frame, so a
// few MB for a 10-minute take) may hold; a reader refuses more rather than fill memory.
inline constexpr std::size_t kMaxManifestBytes = 1u << 20;
inline constexpr std::size_t kMaxAnalysisBytes = 64u << 20;

// "take-000042": the folder name of a take. parse_take_dir_name() is its inverse (nullopt for
// any other name, so stray folders are ignored).
std::string take_dir_name(TakeId id);
std::optional<TakeId> parse_take_dir_name(std::string_view name);

// File names a take may hold: [a-z0-9._-], 1..64 characters, not starting with a dot.
bool valid_file_name(std::string_view name);

}  // namespace easecam::store
