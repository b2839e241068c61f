// The names of a take's folder and files, and its MANIFEST (docs/take-store.md).
#include "easecam/common/take_manifest.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>

#include "easecam/common/crc32.h"
#include "easecam/common/fd.h"
#include "take_files.h"

namespace easecam::store {

using namespace detail;

namespace {

constexpr std::string_view kManifestMagic = "easecam-take";

bool parse_hex32(std::string_view s, uint32_t& out) {
    if (s.size() != 8) return false;
    uint32_t v = 0;
    for (char c : s) {
        int d;
        if (c >= '0' && c <= '9') d = c - '0';
        else if (c >= 'a' && c <= 'f') d = c - 'a' + 10;
        else return false;
        v = (v << 4) | static_cast<uint32_t>(d);
    }
    out = v;
    return true;
}

}  // namespace

// ---- names ----------------------------------------------------------------------------------

std::string take_dir_name(TakeId id) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "take-%06" PRIu32, id);
    return buf;
}

std::optional<TakeId> parse_take_dir_name(std::string_view name) {
    constexpr std::string_view kPrefix = "take-";
    if (name.size() < kPrefix.size() + 6 || name.substr(0, kPrefix.size()) != kPrefix)
        return std::nullopt;
    uint64_t v = 0;
    if (!parse_u64(name.substr(kPrefix.size()), v) || v == 0 || v > UINT32_MAX) return std::nullopt;
    const auto id = static_cast<TakeId>(v);
    if (take_dir_name(id) != name) return std::nullopt;  // one spelling per id
    return id;
}

bool valid_file_name(std::string_view name) {
    if (name.empty() || name.size() > 64 || name.front() == '.') return false;
    return std::all_of(name.begin(), name.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
               c == '-';
    });
}

// ---- MANIFEST -------------------------------------------------------------------------------

const ManifestEntry* Manifest::find(std::string_view name) const {
    for (const ManifestEntry& e : files)
        if (e.name == name) return &e;
    return nullptr;
}

std::string format_manifest(const Manifest& manifest) {
    std::vector<ManifestEntry> files = manifest.files;
    std::sort(files.begin(), files.end(),
              [](const ManifestEntry& a, const ManifestEntry& b) { return a.name < b.name; });
    std::string text = std::string(kManifestMagic) + " " + std::to_string(kFormatVersion) + "\n";
    text += "id " + std::to_string(manifest.id) + "\n";
    for (const ManifestEntry& e : files)
        text += "file " + e.name + " " + std::to_string(e.size) + " crc32 " + hex32(e.crc32) + "\n";
    text += "end crc32 " + hex32(easecam::crc32(text)) + "\n";
    return text;
}

Expected<Manifest> parse_manifest(std::string_view text, const std::string& where) {
    Manifest m;
    bool have_id = false, ended = false;
    std::size_t pos = 0;
    int line_no = 0;
    while (pos < text.size()) {
        const std::size_t nl = text.find('\n', pos);
        if (nl == std::string_view::npos)
            return make_error(where + ": truncated (last line has no newline)");
        const std::string_view line = text.substr(pos, nl - pos);
        const std::size_t line_start = pos;
        pos = nl + 1;
        ++line_no;
        const auto bad = [&](const std::string& why) {
            return make_error(where + ":" + std::to_string(line_no) + ": " + why);
        };
        if (ended) return bad("text after the end line");
        const auto w = split_words(line);
        if (line_no == 1) {
            if (w.size() != 2 || w[0] != kManifestMagic) return bad("not an easecam take manifest");
            uint64_t version = 0;
            if (!parse_u64(w[1], version) || version < 1 || version > kFormatVersion)
                return bad("manifest version '" + std::string(w[1]) + "' is not supported");
            continue;
        }
        if (w.size() == 2 && w[0] == "id") {
            uint64_t id = 0;
            if (have_id || !parse_u64(w[1], id) || id == 0 || id > UINT32_MAX) return bad("bad id line");
            m.id = static_cast<TakeId>(id);
            have_id = true;
        } else if (w.size() == 5 && w[0] == "file" && w[3] == "crc32") {
            ManifestEntry e;
            e.name = std::string(w[1]);
            if (!valid_file_name(e.name) || e.name == kManifestFile) return bad("bad file name '" + e.name + "'");
            if (!parse_u64(w[2], e.size)) return bad("bad size for '" + e.name + "'");
            if (!parse_hex32(w[4], e.crc32)) return bad("bad crc32 for '" + e.name + "'");
            if (m.find(e.name)) return bad("'" + e.name + "' listed twice");
            m.files.push_back(std::move(e));
        } else if (w.size() == 3 && w[0] == "end" && w[1] == "crc32") {
            uint32_t crc = 0;
            if (!parse_hex32(w[2], crc)) return bad("bad end line");
            if (crc != easecam::crc32(text.substr(0, line_start)))
                return make_error(where + ": checksum mismatch (the manifest is corrupt)");
            ended = true;
        } else {
            return bad("unexpected line '" + std::string(line.substr(0, 60)) + "'");
        }
    }
    if (!ended) return make_error(where + ": truncated (no end line)");
    if (!have_id) return make_error(where + ": no id line");
    return m;
}

Expected<ManifestEntry> checksum_file(const std::string& path, std::string_view name) {
    auto opened = open_regular_file(path);  // a FIFO or /dev/zero in a take would never end
    if (!opened) return opened.error();
    const UniqueFd fd = std::move(opened.value());
    ManifestEntry e;
    e.name = std::string(name);
    std::vector<char> buf(1 << 16);  // heap, but small enough for the allocator's caches
    uint32_t crc = 0;
    for (;;) {
        const ssize_t n = ::read(fd.get(), buf.data(), buf.size());
        if (n < 0) {
            if (errno == EINTR) continue;
            return errno_error("cannot read", path);
        }
        if (n == 0) break;
        crc = easecam::crc32({buf.data(), static_cast<std::size_t>(n)}, crc);
        e.size += static_cast<uint64_t>(n);
    }
    e.crc32 = crc;
    return e;
}

namespace detail {

Expected<Manifest> load_manifest(const std::string& dir) {
    const std::string path = join(dir, kManifestFile);
    if (!path_exists(path)) return make_error("'" + dir + "' is not a take (no MANIFEST)", Error::Code::kNotATake);
    auto text = read_regular_file(path, kMaxManifestBytes);
    if (!text) return text.error();
    return parse_manifest(text.value(), path);
}

}  // namespace detail

}  // namespace easecam::store
