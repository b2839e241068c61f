#include "easecam/common/take_store.h"

#include "easecam/algo/fixed_point.h"
#include "easecam/common/crc32.h"
#include "easecam/common/io_fault.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <system_error>

namespace easecam::store {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::string_view kStoreFile = "STORE";
constexpr std::string_view kLockFile = "LOCK";
constexpr std::string_view kNextIdFile = "next-id";
constexpr std::string_view kTakesDir = "takes";
constexpr std::string_view kTmpDir = "tmp";
constexpr std::string_view kTrashDir = "trash";
constexpr std::string_view kStoreMagic = "easecam-take-store";
constexpr std::string_view kManifestMagic = "easecam-take";
constexpr std::string_view kPartialSuffix = ".partial";
constexpr std::string_view kNewSuffix = ".new";

std::string join(const std::string& dir, std::string_view name) {
    std::string p = dir;
    if (!p.empty() && p.back() != '/') p += '/';
    p += name;
    return p;
}

Status make_dir(const std::string& path) {
    const bool made = io_fault::proceed(io_fault::Op::kMkdir, path.c_str()) && ::mkdir(path.c_str(), 0755) == 0;
    if (!made && errno != EEXIST)
        return errno_error("cannot create directory", path);
    return {};
}

Status remove_tree(const std::string& path) {
    if (!io_fault::proceed(io_fault::Op::kRemove, path.c_str())) return errno_error("cannot remove", path);
    std::error_code ec;
    fs::remove_all(path, ec);
    if (ec) return make_error("cannot remove '" + path + "': " + ec.message());
    return {};
}

// Names in a directory (no "." or ".."), sorted; a missing directory is empty.
std::vector<std::string> dir_names(const std::string& dir) {
    std::vector<std::string> names;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        names.push_back(it->path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

uint64_t tree_bytes(const std::string& dir) {
    uint64_t total = 0;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code ec2;
        if (it->is_regular_file(ec2)) {
            const auto n = it->file_size(ec2);
            if (!ec2) total += n;
        }
    }
    return total;
}

// Bytes of a file, or of every file under a folder; 0 when absent.
uint64_t path_bytes(const std::string& path) {
    struct stat st {};
    if (::lstat(path.c_str(), &st) != 0) return 0;
    if (S_ISREG(st.st_mode)) return static_cast<uint64_t>(st.st_size);
    return S_ISDIR(st.st_mode) ? tree_bytes(path) : 0;
}

// Moves a store's running total by what `paths` (a take folder, a file and its temp) gained or
// lost from construction to destruction, whatever path the change took (errors included): the
// cost of one take's folder, not of the store.
class UsedBytesChange {
public:
    UsedBytesChange(std::atomic<uint64_t>* total, std::vector<std::string> paths)
        : total_(total), paths_(std::move(paths)), before_(total_ ? bytes() : 0) {}
    UsedBytesChange(const UsedBytesChange&) = delete;
    UsedBytesChange& operator=(const UsedBytesChange&) = delete;
    ~UsedBytesChange() {
        if (total_) total_->fetch_add(bytes() - before_);  // modular: a loss subtracts
    }

private:
    uint64_t bytes() const {
        uint64_t n = 0;
        for (const std::string& p : paths_) n += path_bytes(p);
        return n;
    }
    std::atomic<uint64_t>* total_;
    std::vector<std::string> paths_;
    uint64_t before_;
};

bool path_exists(const std::string& path) {
    struct stat st {};
    return ::lstat(path.c_str(), &st) == 0;
}

std::string hex32(uint32_t v) {
    char buf[9];
    std::snprintf(buf, sizeof buf, "%08" PRIx32, v);
    return buf;
}

std::string megabytes(uint64_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f MB", static_cast<double>(bytes) / 1e6);
    return buf;
}

bool parse_u64(std::string_view s, uint64_t& out) {
    if (s.empty() || s.size() > 19) return false;
    uint64_t v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return false;
        v = v * 10 + static_cast<uint64_t>(c - '0');
    }
    out = v;
    return true;
}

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

std::vector<std::string_view> split_words(std::string_view line) {
    std::vector<std::string_view> words;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && line[i] == ' ') ++i;
        const std::size_t start = i;
        while (i < line.size() && line[i] != ' ') ++i;
        if (i > start) words.push_back(line.substr(start, i - start));
    }
    return words;
}

// next-id holds "N\n". (Its newline once made every read fail, so that ids were recomputed from
// the takes present and the id of a removed newest take came back: docs/reliability.md.)
bool parse_next_id(std::string_view text, uint64_t& out) {
    const auto words = split_words(text.substr(0, text.find('\n')));
    return words.size() == 1 && parse_u64(words[0], out);
}

std::optional<TakeId> parse_partial_name(std::string_view name) {
    if (name.size() <= kPartialSuffix.size() ||
        name.substr(name.size() - kPartialSuffix.size()) != kPartialSuffix)
        return std::nullopt;
    return parse_take_dir_name(name.substr(0, name.size() - kPartialSuffix.size()));
}

Status sync_path(const std::string& path) {
    UniqueFd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
    if (!fd) return errno_error("cannot open", path);
    return sync_file(fd.get(), path);
}

// unlink() through the seam; what repair deletes may already be gone.
void remove_file(const std::string& path) {
    if (io_fault::proceed(io_fault::Op::kRemove, path.c_str())) ::unlink(path.c_str());
}

// Reads the MANIFEST of a take folder.
Expected<Manifest> load_manifest(const std::string& dir) {
    const std::string path = join(dir, kManifestFile);
    if (!path_exists(path)) return make_error("'" + dir + "' is not a take (no MANIFEST)");
    auto text = read_regular_file(path, kMaxManifestBytes);
    if (!text) return text.error();
    return parse_manifest(text.value(), path);
}

// Typed access to the members of a JSON object, with messages naming the key.
struct JsonFields {
    const json& j;
    const std::string& where;

    Error missing(const char* key, const char* type) const {
        return make_error(where + ": key '" + key + "' is missing or not " + type);
    }
    template <class T>
    Status integer(const char* key, T& out) const {
        auto it = j.find(key);
        if (it == j.end() || !it->is_number_integer()) return missing(key, "an integer");
        out = it->get<T>();
        return {};
    }
    Status text(const char* key, std::string& out) const {
        auto it = j.find(key);
        if (it == j.end() || !it->is_string()) return missing(key, "a string");
        out = it->get<std::string>();
        return {};
    }
    Status boolean(const char* key, bool& out) const {
        auto it = j.find(key);
        if (it == j.end() || !it->is_boolean()) return missing(key, "true or false");
        out = it->get<bool>();
        return {};
    }
};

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

// ---- metadata -------------------------------------------------------------------------------

json meta_to_json(const TakeMeta& m) {
    json drops = json::array();
    for (const DropEvent& d : m.drop_events) drops.push_back({d.before_frame, d.count});
    const double fps = m.fps_den > 0 ? static_cast<double>(m.fps_num) / m.fps_den : 0.0;
    return {
        {"format", kFormatVersion},
        {"id", m.id},
        {"time", m.time_utc},
        {"width", m.width},
        {"height", m.height},
        {"fps_num", m.fps_num},
        {"fps_den", m.fps_den},
        {"fps", fps},
        {"frames", m.frames},
        {"duration_s", fps > 0 ? m.frames / fps : 0.0},
        {"drops", m.drops},
        {"drop_events", std::move(drops)},
        {"rejected", m.rejected},
        {"stop_reason", m.stop_reason},
        {"camera", m.camera},
        {"firmware", m.firmware},
        {"durations", {{"recording_ms", m.recording_ms}, {"analysis_ms", m.analysis_ms}}},
        {"config", m.config},
    };
}

Expected<TakeMeta> meta_from_json(const json& j, const std::string& where) {
    if (!j.is_object()) return make_error(where + ": \"take\" is not an object");
    const JsonFields f{j, where};
    TakeMeta m;
    int format = 0;
    if (Status s = f.integer("format", format); !s) return s.error();
    if (format < 1 || format > kFormatVersion)
        return make_error(where + ": take format " + std::to_string(format) +
                          " is not supported (this build reads up to " +
                          std::to_string(kFormatVersion) + ")");
    for (Status s : {f.integer("id", m.id), f.text("time", m.time_utc), f.integer("width", m.width),
                     f.integer("height", m.height), f.integer("fps_num", m.fps_num),
                     f.integer("fps_den", m.fps_den), f.integer("frames", m.frames),
                     f.integer("drops", m.drops), f.boolean("rejected", m.rejected),
                     f.text("stop_reason", m.stop_reason), f.text("camera", m.camera),
                     f.text("firmware", m.firmware)})
        if (!s) return s.error();
    auto drops = j.find("drop_events");
    if (drops == j.end() || !drops->is_array()) return f.missing("drop_events", "an array");
    for (const json& d : *drops) {
        if (!d.is_array() || d.size() != 2 || !d[0].is_number_integer() || !d[1].is_number_integer())
            return make_error(where + ": drop_events holds an entry that is not [frame, count]");
        m.drop_events.push_back({d[0].get<int32_t>(), d[1].get<int32_t>()});
    }
    auto durations = j.find("durations");
    if (durations == j.end() || !durations->is_object()) return f.missing("durations", "an object");
    const JsonFields fd{*durations, where};
    for (Status s : {fd.integer("recording_ms", m.recording_ms), fd.integer("analysis_ms", m.analysis_ms)})
        if (!s) return s.error();
    auto config = j.find("config");
    if (config == j.end() || !config->is_object()) return f.missing("config", "an object");
    m.config = *config;
    return m;
}

json make_analysis_document(json analysis, const TakeMeta& meta) {
    analysis["take"] = meta_to_json(meta);
    return analysis;
}

std::string dump_document(const json& document) { return document.dump() + "\n"; }

namespace {

// A value of analysis.json that is not what the firmware writes (the file may come from anywhere).
struct BadValue {
    std::string message;
};

// A q8 or q30 fraction written as a JSON number: it must fit the integer it came from.
int32_t fixed_from(const json& v, double scale, const char* what) {
    if (!v.is_number()) throw BadValue{std::string(what) + " is not a number"};
    const double x = v.get<double>() * scale;
    if (!std::isfinite(x) || x < INT32_MIN || x > INT32_MAX) throw BadValue{std::string(what) + " is out of range"};
    return static_cast<int32_t>(std::llround(x));
}

// A frame index: an integer in 0..frames-1.
int32_t frame_from(const json& v, int32_t frames, const char* what) {
    const bool in_range = v.is_number_unsigned()  ? v.get<uint64_t>() < static_cast<uint64_t>(frames)
                          : v.is_number_integer() ? v.get<int64_t>() >= 0 && v.get<int64_t>() < frames
                                                  : false;
    if (!in_range) throw BadValue{std::string(what) + " is not a frame of the take"};
    return static_cast<int32_t>(v.get<int64_t>());
}

// Frames ts..te of a segment, ts < te, both frames of the take.
algo::Segment segment_from(const json& v, int32_t frames, const char* what) {
    if (!v.is_object()) throw BadValue{std::string(what) + " is not {ts, te}"};
    const algo::Segment seg{frame_from(v.at("ts"), frames, what), frame_from(v.at("te"), frames, what)};
    if (seg.te <= seg.ts) throw BadValue{std::string(what) + " ends before it starts"};
    return seg;
}

}  // namespace

Status analysis_from_json(const json& j, algo::TakeAnalysis& out) {
    const std::string where = "analysis";
    try {
        if (!j.is_object()) return make_error("analysis: not a JSON object");
        const JsonFields f{j, where};
        int32_t frames = 0;
        if (Status s = f.integer("frames", frames); !s) return s;
        if (frames < 0 || frames > algo::kMaxTakeFrames)
            return make_error("analysis: frames " + std::to_string(frames) + " is out of range 0.." +
                              std::to_string(algo::kMaxTakeFrames));
        const json& speed = j.at("speed");
        const json& marker = j.at("marker");
        if (!speed.is_array() || static_cast<int32_t>(speed.size()) != frames ||
            !marker.is_array() || static_cast<int32_t>(marker.size()) != frames)
            return make_error("analysis: speed and marker must hold one entry per frame");
        out.frames = frames;
        for (int32_t t = 0; t < frames; ++t) {
            const auto i = static_cast<std::size_t>(t);
            const json& v = speed[i];
            out.speed_valid[i] = v.is_null() ? 0 : 1;
            out.speed_q8[i] = v.is_null() ? 0 : fixed_from(v, algo::kOneQ8, "a speed");
            const json& m = marker[i];
            if (!m.is_array() || m.size() != 2) return make_error("analysis: a marker is not [x, y]");
            out.marker[i] = {fixed_from(m[0], algo::kOneQ8, "a marker"), fixed_from(m[1], algo::kOneQ8, "a marker")};
        }
        out.offset_q8 = fixed_from(j.at("offset"), algo::kOneQ8, "offset");
        if (Status s = f.boolean("offset_auto", out.offset_automatic); !s) return s;
        const json& seg = j.at("segment");
        out.segment_found = !seg.is_null();
        out.segment = out.segment_found ? segment_from(seg, frames, "segment") : algo::Segment{};
        const json& timing = j.at("timing");
        if (!timing.is_array() || timing.size() > static_cast<std::size_t>(algo::kMaxTakeFrames))
            return make_error("analysis: timing is not an array of at most kMaxTakeFrames values");
        out.timing_count = static_cast<int32_t>(timing.size());
        for (std::size_t i = 0; i < timing.size(); ++i)
            out.timing_q30[i] = fixed_from(timing[i], algo::kOneQ30, "a timing value");
        const json& gestures = j.at("gestures");
        if (!gestures.is_array() || gestures.size() > static_cast<std::size_t>(algo::kMaxGestures))
            return make_error("analysis: gestures is not an array of at most kMaxGestures segments");
        out.gesture_count = static_cast<int32_t>(gestures.size());
        for (std::size_t g = 0; g < gestures.size(); ++g) out.gestures[g] = segment_from(gestures[g], frames, "a gesture");
        if (Status s = f.boolean("marker_auto", out.marker_automatic); !s) return s;
        if (Status s = f.integer("marker_frame", out.marker_frame); !s) return s;
    } catch (const json::exception& e) {
        return make_error(std::string("analysis: ") + e.what());
    } catch (const BadValue& e) {
        return make_error("analysis: " + e.message);
    }
    return {};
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

// ---- reading --------------------------------------------------------------------------------

std::string StoredTake::file_path(std::string_view name) const {
    for (const auto& [n, p] : paths)
        if (n == name) return p;
    return {};
}

Expected<StoredTake> read_take_dir(const std::string& dir, Verify verify) {
    StoredTake take;
    take.dir = dir;
    auto manifest = load_manifest(dir);
    if (!manifest) return manifest.error();
    take.manifest = std::move(manifest.value());
    if (!take.manifest.find(kAnalysisFile))
        return make_error(join(dir, kManifestFile) + ": lists no analysis.json");

    for (const ManifestEntry& want : take.manifest.files) {
        const bool full = verify == Verify::kAll || want.name == kAnalysisFile;
        const std::string path = join(dir, want.name);
        std::string found_path;
        std::string first_problem;
        for (const std::string& candidate : {path, path + std::string(kNewSuffix)}) {
            struct stat st {};
            if (::stat(candidate.c_str(), &st) != 0) {
                if (first_problem.empty()) first_problem = "missing";
                continue;
            }
            if (static_cast<uint64_t>(st.st_size) != want.size) {
                if (first_problem.empty())
                    first_problem = "size mismatch (corrupt or truncated): MANIFEST records " +
                                    std::to_string(want.size) + " bytes, the file has " +
                                    std::to_string(st.st_size);
                continue;
            }
            if (full) {
                auto got = checksum_file(candidate, want.name);
                if (!got) return got.error();
                if (got->crc32 != want.crc32) {
                    if (first_problem.empty())
                        first_problem = "checksum mismatch (corrupt): MANIFEST records crc32 " +
                                        hex32(want.crc32) + ", the file has " + hex32(got->crc32);
                    continue;
                }
            }
            found_path = candidate;
            break;
        }
        if (found_path.empty()) return make_error(path + ": " + first_problem);
        take.paths.emplace_back(want.name, found_path);
    }

    const std::string analysis_path = take.file_path(kAnalysisFile);
    auto text = read_regular_file(analysis_path, kMaxAnalysisBytes);
    if (!text) return text.error();
    try {
        take.document = json::parse(text.value());
    } catch (const json::exception& e) {
        return make_error(analysis_path + ": " + e.what());
    }
    if (!take.document.is_object() || !take.document.contains("take"))
        return make_error(analysis_path + ": has no \"take\" object");
    auto meta = meta_from_json(take.document["take"], analysis_path);
    if (!meta) return meta.error();
    take.meta = std::move(meta.value());
    if (take.meta.id != take.manifest.id)
        return make_error(dir + ": MANIFEST is for take " + std::to_string(take.manifest.id) +
                          " but analysis.json for take " + std::to_string(take.meta.id));
    return take;
}

// ---- the store ------------------------------------------------------------------------------

namespace {

// What creating a store writes before its STORE marker: a folder holding nothing else is one
// whose creation was interrupted, and may be completed.
bool is_creation_leftover(const std::string& root, const std::string& name) {
    struct stat st {};
    if (::lstat(join(root, name).c_str(), &st) != 0) return true;  // gone meanwhile
    // STORE.tmp: the marker's atomic write was cut short (write_file_atomic's temp name)
    if (name == kLockFile || name == std::string(kStoreFile) + ".tmp") return S_ISREG(st.st_mode);
    if (name == kTakesDir || name == kTmpDir || name == kTrashDir)
        return S_ISDIR(st.st_mode) && dir_names(join(root, name)).empty();
    return false;
}

Status check_new_store_root(const std::string& root) {
    struct stat st {};
    if (::stat(root.c_str(), &st) != 0) return errno_error("cannot open", root);
    if (!S_ISDIR(st.st_mode)) return make_error("'" + root + "' is not a folder");
    std::vector<std::string> foreign;
    for (const std::string& n : dir_names(root))
        if (!is_creation_leftover(root, n)) foreign.push_back(n);
    if (foreign.empty()) return {};
    std::string shown;
    for (std::size_t i = 0; i < foreign.size() && i < 3; ++i) shown += (i ? ", " : "") + foreign[i];
    if (foreign.size() > 3) shown += ", ... (" + std::to_string(foreign.size()) + " entries)";
    return make_error("'" + root + "' is not an easecam take store (no STORE file) and is not empty (it holds " +
                      shown + "); nothing was changed in it. Give a new or empty folder, or an existing store");
}

}  // namespace

Expected<TakeStore> TakeStore::open(const std::string& root, const StoreOptions& options) {
    TakeStore store;
    store.root_ = root;
    store.options_ = options;
    const std::string marker = join(root, kStoreFile);

    if (options.read_only) {
        if (!path_exists(marker)) return make_error("no take store at '" + root + "' (no STORE file)");
    } else {
        if (!path_exists(root)) {
            if (!options.create) return make_error("no take store at '" + root + "'");
            std::error_code ec;
            fs::create_directories(root, ec);
            if (ec) return make_error("cannot create take store '" + root + "': " + ec.message());
        }
        // A folder is made a store only when it is empty (or holds what an interrupted creation
        // left): the repair below deletes in tmp/ and trash/, and a user's folder is not ours.
        if (!path_exists(marker))
            if (Status s = check_new_store_root(root); !s) return s.error();
        const std::string lock_path = join(root, kLockFile);
        store.lock_.reset(::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644));
        if (!store.lock_) return errno_error("cannot open", lock_path);
        if (::flock(store.lock_.get(), LOCK_EX | LOCK_NB) != 0)
            return make_error("take store '" + root + "' is in use by another process");
        if (!path_exists(marker)) {
            if (!options.create) return make_error("no take store at '" + root + "' (no STORE file)");
            for (std::string_view d : {kTakesDir, kTmpDir, kTrashDir})
                if (Status s = make_dir(join(root, d)); !s) return s.error();
            if (Status s = write_file_atomic(marker, std::string(kStoreMagic) + " " +
                                                         std::to_string(kFormatVersion) + "\n");
                !s)
                return s.error();
        }
    }

    auto text = read_file(marker);
    if (!text) return text.error();
    const auto words = split_words(std::string_view(text.value()).substr(0, text->find('\n')));
    uint64_t version = 0;
    if (words.size() != 2 || words[0] != kStoreMagic || !parse_u64(words[1], version))
        return make_error(marker + ": not an easecam take store");
    if (version < 1 || version > kFormatVersion)
        return make_error(marker + ": store format " + std::string(words[1]) +
                          " is not supported (this build handles up to " +
                          std::to_string(kFormatVersion) + ")");

    if (!options.read_only) {
        for (std::string_view d : {kTakesDir, kTmpDir, kTrashDir})
            if (Status s = make_dir(join(root, d)); !s) return s.error();
        if (Status s = store.repair(); !s) return s.error();
        // The one walk: from here on every write, commit, removal and abort keeps the total.
        store.used_bytes_ = std::make_shared<std::atomic<uint64_t>>(store.measure_used_bytes());
    } else {
        uint64_t next = 0;
        if (auto t = read_file(join(root, kNextIdFile)); t && parse_next_id(*t, next))
            store.next_id_ = static_cast<TakeId>(std::max<uint64_t>(next, 1));
    }
    return store;
}

Status TakeStore::repair() {
    const std::string takes = join(root_, kTakesDir);
    const std::string tmp = join(root_, kTmpDir);
    const std::string trash = join(root_, kTrashDir);

    // Ids seen anywhere, before anything is removed: none of them is ever handed out again.
    uint64_t highest = 0;
    for (const std::string& n : dir_names(takes))
        if (auto id = parse_take_dir_name(n)) highest = std::max<uint64_t>(highest, *id);
    for (const std::string& n : dir_names(tmp))
        if (auto id = parse_partial_name(n)) highest = std::max<uint64_t>(highest, *id);
    for (const std::string& n : dir_names(trash))
        if (auto id = parse_take_dir_name(n)) highest = std::max<uint64_t>(highest, *id);

    // Only what the store itself puts there is removed (take-N.partial/ in tmp/, take-N/ in
    // trash/); anything else was put there by someone else and is left alone.
    for (const std::string& n : dir_names(tmp)) {
        if (!parse_partial_name(n)) continue;
        if (Status s = remove_tree(join(tmp, n)); !s) return s;
        recovery_log_.push_back("removed uncommitted " + n + " from tmp/");
    }
    for (const std::string& n : dir_names(trash)) {
        if (!parse_take_dir_name(n)) continue;
        if (Status s = remove_tree(join(trash, n)); !s) return s;
        recovery_log_.push_back("finished removing " + n);
    }

    // Interrupted replace_files(): roll forward when the MANIFEST already names the new content,
    // else back.
    for (const std::string& n : dir_names(takes)) {
        if (!parse_take_dir_name(n)) continue;
        const std::string dir = join(takes, n);
        bool changed = false;
        auto manifest = load_manifest(dir);
        for (const std::string& f : dir_names(dir)) {
            const std::string path = join(dir, f);
            if (f.size() > 4 && f.substr(f.size() - 4) == ".tmp") {
                remove_file(path);
                changed = true;
                continue;
            }
            if (f.size() <= kNewSuffix.size() || f.substr(f.size() - kNewSuffix.size()) != kNewSuffix)
                continue;
            const std::string base = f.substr(0, f.size() - kNewSuffix.size());
            const ManifestEntry* want = manifest ? manifest->find(base) : nullptr;
            auto got = checksum_file(path, base);
            if (want && got && got->size == want->size && got->crc32 == want->crc32) {
                if (Status s = rename_file(path, join(dir, base)); !s) return s;
                recovery_log_.push_back(n + ": finished an interrupted update of " + base);
            } else {
                remove_file(path);
                recovery_log_.push_back(n + ": undid an interrupted update of " + base);
            }
            changed = true;
        }
        if (changed)
            if (Status s = fsync_dir(dir); !s) return s;
        if (!manifest) recovery_log_.push_back(n + ": " + manifest.error().message);
    }
    if (!recovery_log_.empty()) {
        for (const std::string& d : {tmp, trash, takes})
            if (Status s = fsync_dir(d); !s) return s;
    }

    const std::string next_path = join(root_, kNextIdFile);
    uint64_t recorded = 0;
    if (auto t = read_file(next_path)) {
        if (!parse_next_id(*t, recorded)) {
            recorded = 0;
            recovery_log_.push_back("next-id was unreadable; recomputed from the takes present");
        }
    }
    const uint64_t next = std::max<uint64_t>({recorded, highest + 1, 1});
    if (next > UINT32_MAX) return make_error("take store '" + root_ + "': take ids exhausted");
    next_id_ = static_cast<TakeId>(next);
    if (next != recorded)
        if (Status s = write_next_id(next); !s) return s;
    return {};
}

Status TakeStore::write_next_id(uint64_t next) {
    const std::string path = join(root_, kNextIdFile);
    UsedBytesChange change(used_bytes_.get(), {path, path + ".tmp"});
    return write_file_atomic(path, std::to_string(next) + "\n");
}

uint64_t TakeStore::measure_used_bytes() const {
    uint64_t total = 0;
    for (std::string_view name : {kTakesDir, kTmpDir, kTrashDir}) total += path_bytes(join(root_, name));
    for (std::string_view name : {kStoreFile, kLockFile, kNextIdFile})
        total += path_bytes(join(root_, name)) + path_bytes(join(root_, name) + ".tmp");
    return total;
}

std::string TakeStore::take_path(TakeId id) const {
    return join(join(root_, kTakesDir), take_dir_name(id));
}

bool TakeStore::contains(TakeId id) const { return path_exists(take_path(id)); }

Expected<std::vector<TakeId>> TakeStore::list() const {
    const std::string takes = join(root_, kTakesDir);
    std::error_code ec;
    if (!fs::is_directory(takes, ec)) return make_error("take store '" + root_ + "' has no takes/ folder");
    std::vector<TakeId> ids;
    for (const std::string& n : dir_names(takes))
        if (auto id = parse_take_dir_name(n)) ids.push_back(*id);
    std::sort(ids.begin(), ids.end());
    return ids;
}

Expected<StoredTake> TakeStore::read(TakeId id, Verify verify) const {
    if (!contains(id)) return make_error("take " + std::to_string(id) + " is not in '" + root_ + "'");
    return read_take_dir(take_path(id), verify);
}

Expected<SpaceInfo> TakeStore::space() const {
    SpaceInfo info;
    info.used_bytes = used_bytes_ ? used_bytes_->load() : measure_used_bytes();
    info.budget_bytes = options_.budget_bytes;
    struct statvfs vfs {};
    if (::statvfs(root_.c_str(), &vfs) != 0) return errno_error("cannot query free space of", root_);
    info.fs_free_bytes = static_cast<uint64_t>(vfs.f_bavail) * vfs.f_frsize;
    info.available_bytes =
        info.fs_free_bytes > options_.min_free_bytes ? info.fs_free_bytes - options_.min_free_bytes : 0;
    if (info.budget_bytes > 0)
        info.available_bytes = std::min(
            info.available_bytes, info.budget_bytes > info.used_bytes ? info.budget_bytes - info.used_bytes : 0);
    return info;
}

Status TakeStore::check_space(uint64_t bytes) const {
    auto info = space();
    if (!info) return info.error();
    if (bytes <= info->available_bytes) return {};
    std::string msg = "storage full: a take needs up to " + megabytes(bytes) + ", " +
                      megabytes(info->available_bytes) + " available (store holds " +
                      megabytes(info->used_bytes);
    if (info->budget_bytes > 0) msg += " of a " + megabytes(info->budget_bytes) + " budget";
    msg += "; filesystem has " + megabytes(info->fs_free_bytes) + " free)";
    return make_error(msg);
}

Expected<TakeWriter> TakeStore::begin_take(uint64_t reserve_bytes) {
    if (options_.read_only) return make_error("take store '" + root_ + "' is open read-only");
    if (Status s = check_space(reserve_bytes); !s) return s.error();
    const TakeId id = next_id_;
    if (id == UINT32_MAX) return make_error("take store '" + root_ + "': take ids exhausted");
    // The id is spent before anything of the take exists, so a crash can never hand it out twice.
    if (Status s = write_next_id(uint64_t{id} + 1); !s) return s.error();
    next_id_ = id + 1;
    return begin(id, reserve_bytes);
}

Expected<TakeWriter> TakeStore::begin_import(TakeId id, uint64_t reserve_bytes) {
    if (options_.read_only) return make_error("take store '" + root_ + "' is open read-only");
    if (id == 0) return make_error("take id 0 is not valid");
    if (contains(id)) return make_error(take_dir_name(id) + " is already in '" + root_ + "'");
    if (Status s = check_space(reserve_bytes); !s) return s.error();
    if (id >= next_id_) {
        if (Status s = write_next_id(uint64_t{id} + 1); !s) return s.error();
        next_id_ = id + 1;
    }
    return begin(id, reserve_bytes);
}

Expected<TakeWriter> TakeStore::begin(TakeId id, uint64_t reserve_bytes) {
    TakeWriter w;
    w.id_ = id;
    w.tmp_dir_ = join(join(root_, kTmpDir), take_dir_name(id) + std::string(kPartialSuffix));
    w.takes_dir_ = join(root_, kTakesDir);
    w.final_dir_ = join(w.takes_dir_, take_dir_name(id));
    w.reserve_bytes_ = reserve_bytes;
    w.used_bytes_ = used_bytes_;
    if (path_exists(w.tmp_dir_)) return make_error(w.tmp_dir_ + " is being written already");
    if (!io_fault::proceed(io_fault::Op::kMkdir, w.tmp_dir_.c_str()) || ::mkdir(w.tmp_dir_.c_str(), 0755) != 0)
        return errno_error("cannot create directory", w.tmp_dir_);
    return w;
}

Status TakeStore::replace_files(TakeId id, const std::vector<std::pair<std::string, std::string>>& files) {
    std::vector<std::string> names;
    for (const auto& f : files) names.push_back(f.first);
    return replace_files_with(id, names, [&files](std::size_t i, int fd, const std::string& path) -> Expected<ManifestEntry> {
        const std::string& bytes = files[i].second;
        if (Status s = write_all(fd, bytes, path); !s) return s.error();
        return ManifestEntry{files[i].first, bytes.size(), easecam::crc32(bytes)};
    });
}

Status TakeStore::replace_files_from(TakeId id, const std::vector<std::pair<std::string, std::string>>& sources) {
    std::vector<std::string> names;
    for (const auto& f : sources) names.push_back(f.first);
    std::vector<char> buf(1 << 20);
    return replace_files_with(id, names, [&](std::size_t i, int fd, const std::string& path) -> Expected<ManifestEntry> {
        const std::string& from = sources[i].second;
        auto in = open_regular_file(from);
        if (!in) return in.error();
        ManifestEntry e{sources[i].first, 0, 0};
        for (;;) {
            const ssize_t n = ::read(in->get(), buf.data(), buf.size());
            if (n < 0 && errno == EINTR) continue;
            if (n < 0) return errno_error("cannot read", from);
            if (n == 0) break;
            const std::string_view chunk(buf.data(), static_cast<std::size_t>(n));
            if (Status s = write_all(fd, chunk, path); !s) return s.error();
            e.crc32 = easecam::crc32(chunk, e.crc32);
            e.size += chunk.size();
        }
        return e;
    });
}

Status TakeStore::replace_files_with(TakeId id, const std::vector<std::string>& names, const WriteNewFile& write) {
    if (options_.read_only) return make_error("take store '" + root_ + "' is open read-only");
    const std::string dir = take_path(id);
    auto manifest = load_manifest(dir);
    if (!manifest) return manifest.error();
    UsedBytesChange change(used_bytes_.get(), {dir});
    for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string& name = names[i];
        if (!valid_file_name(name) || name == kManifestFile)
            return make_error("cannot store a file named '" + name + "' in a take");
        const std::string path = join(dir, name) + std::string(kNewSuffix);
        UniqueFd fd(create_file(path, O_TRUNC));
        if (!fd) return errno_error("cannot create", path);
        auto e = write(i, fd.get(), path);
        if (!e) return e.error();
        if (Status s = sync_file(fd.get(), path); !s) return s;
        auto it = std::find_if(manifest->files.begin(), manifest->files.end(),
                               [&e](const ManifestEntry& m) { return m.name == e->name; });
        if (it != manifest->files.end()) *it = *e;
        else manifest->files.push_back(*e);
    }
    if (Status s = fsync_dir(dir); !s) return s;
    // The commit point: from here on the new content is the take.
    if (Status s = write_file_atomic(join(dir, kManifestFile), format_manifest(*manifest)); !s) return s;
    for (const std::string& name : names) {
        const std::string path = join(dir, name);
        if (Status s = rename_file(path + std::string(kNewSuffix), path); !s) return s;
    }
    return fsync_dir(dir);
}

Status TakeStore::set_rejected(TakeId id, bool rejected) {
    auto take = read(id, Verify::kMetadata);
    if (!take) return take.error();
    json doc = std::move(take->document);
    doc["take"]["rejected"] = rejected;
    return replace_files(id, {{std::string(kAnalysisFile), dump_document(doc)}});
}

Status TakeStore::remove(TakeId id) {
    if (options_.read_only) return make_error("take store '" + root_ + "' is open read-only");
    if (!contains(id)) return make_error("take " + std::to_string(id) + " is not in '" + root_ + "'");
    const std::string trash = join(join(root_, kTrashDir), take_dir_name(id));
    UsedBytesChange change(used_bytes_.get(), {take_path(id), trash});
    if (path_exists(trash))
        if (Status s = remove_tree(trash); !s) return s;
    if (!io_fault::proceed(io_fault::Op::kRename, trash.c_str()) ||
        ::rename(take_path(id).c_str(), trash.c_str()) != 0)
        return errno_error("cannot remove", take_path(id));
    if (Status s = fsync_dir(join(root_, kTakesDir)); !s) return s;
    return remove_tree(trash);
}

// ---- writing --------------------------------------------------------------------------------

TakeWriter::TakeWriter(TakeWriter&& o) noexcept
    : used_bytes_(std::move(o.used_bytes_)), id_(o.id_), tmp_dir_(std::move(o.tmp_dir_)), final_dir_(std::move(o.final_dir_)),
      takes_dir_(std::move(o.takes_dir_)), reserve_bytes_(o.reserve_bytes_),
      bytes_written_(o.bytes_written_), frame_bytes_(o.frame_bytes_),
      frames_written_(o.frames_written_), frames_(std::move(o.frames_)),
      frames_finished_(o.frames_finished_), done_(o.done_) {
    o.done_ = true;
}

TakeWriter& TakeWriter::operator=(TakeWriter&& o) noexcept {
    if (this != &o) {
        abandon();
        used_bytes_ = std::move(o.used_bytes_);
        id_ = o.id_;
        tmp_dir_ = std::move(o.tmp_dir_);
        final_dir_ = std::move(o.final_dir_);
        takes_dir_ = std::move(o.takes_dir_);
        reserve_bytes_ = o.reserve_bytes_;
        bytes_written_ = o.bytes_written_;
        frame_bytes_ = o.frame_bytes_;
        frames_written_ = o.frames_written_;
        frames_ = std::move(o.frames_);
        frames_finished_ = o.frames_finished_;
        done_ = o.done_;
        o.done_ = true;
    }
    return *this;
}

TakeWriter::~TakeWriter() { abandon(); }

void TakeWriter::abandon() {
    if (done_) return;
    done_ = true;
    frames_.reset();
    (void)remove_tree(tmp_dir_);
    settle(path_bytes(tmp_dir_));  // 0 unless the removal failed (repair finishes it at the next open)
}

void TakeWriter::settle(uint64_t on_disk_bytes) {
    if (!used_bytes_) return;
    used_bytes_->fetch_add(on_disk_bytes - bytes_written_);  // modular: less on disk subtracts
    used_bytes_.reset();
}

Status TakeWriter::charge(uint64_t bytes) {
    if (reserve_bytes_ > 0 && bytes_written_ + bytes > reserve_bytes_)
        return make_error(take_dir_name(id_) + ": the take has used up its reserved " +
                          megabytes(reserve_bytes_));
    bytes_written_ += bytes;
    if (used_bytes_) used_bytes_->fetch_add(bytes);  // counted as written until the take settles
    return {};
}

std::string TakeWriter::frames_path() const { return join(tmp_dir_, kFramesFile); }

Status TakeWriter::start_frames(const media::Y4mInfo& info) {
    if (done_) return make_error("take writer is spent");
    if (frames_ || path_exists(frames_path())) return make_error(frames_path() + " exists already");
    auto w = media::Y4mWriter::create(frames_path(), info);
    if (!w) return w.error();
    frames_.emplace(std::move(w.value()));
    frame_bytes_ = 6 + frames_->info().luma_bytes() + frames_->info().chroma_bytes();
    return charge(64);  // the stream header
}

Status TakeWriter::write_frame(std::span<const uint8_t> luma) {
    if (!frames_ || frames_finished_) return make_error("take writer: frames are not open");
    if (Status s = charge(frame_bytes_); !s) return s;
    if (Status s = frames_->write_frame(luma); !s) return s;
    ++frames_written_;
    return {};
}

Status TakeWriter::finish_frames() {
    if (!frames_) return make_error("take writer: no frames were started");
    if (frames_finished_) return {};
    frames_finished_ = true;
    return frames_->close(/*sync=*/true);
}

Status TakeWriter::write_file(std::string_view name, std::string_view bytes) {
    if (done_) return make_error("take writer is spent");
    if (!valid_file_name(name) || name == kManifestFile || (frames_ && name == kFramesFile))
        return make_error("cannot store a file named '" + std::string(name) + "' in a take");
    if (Status s = charge(bytes.size()); !s) return s;
    const std::string path = join(tmp_dir_, name);
    UniqueFd fd(create_file(path, O_TRUNC));
    if (!fd) return errno_error("cannot create", path);
    return write_all(fd.get(), bytes, path);
}

Status TakeWriter::append_file(std::string_view name, std::string_view bytes) {
    if (done_) return make_error("take writer is spent");
    if (!valid_file_name(name) || name == kManifestFile || (frames_ && name == kFramesFile))
        return make_error("cannot store a file named '" + std::string(name) + "' in a take");
    if (Status s = charge(bytes.size()); !s) return s;
    const std::string path = join(tmp_dir_, name);
    UniqueFd fd(create_file(path, O_APPEND));
    if (!fd) return errno_error("cannot open", path);
    return write_all(fd.get(), bytes, path);
}

Expected<TakeId> TakeWriter::commit() {
    if (done_) return make_error("take writer is spent");
    if (frames_ && !frames_finished_)
        if (Status s = finish_frames(); !s) return s.error();
    Manifest manifest;
    manifest.id = id_;
    for (const std::string& name : dir_names(tmp_dir_)) {
        if (name == kManifestFile) continue;
        if (!valid_file_name(name)) return make_error(join(tmp_dir_, name) + ": not a take file name");
        const std::string path = join(tmp_dir_, name);
        auto e = checksum_file(path, name);
        if (!e) return e.error();
        if (Status s = sync_path(path); !s) return s.error();
        manifest.files.push_back(std::move(e.value()));
    }
    if (!manifest.find(kAnalysisFile))
        return make_error(take_dir_name(id_) + ": cannot commit a take without analysis.json");
    {
        const std::string path = join(tmp_dir_, kManifestFile);
        UniqueFd fd(create_file(path, O_TRUNC));
        if (!fd) return errno_error("cannot create", path);
        if (Status s = write_all(fd.get(), format_manifest(manifest), path); !s) return s.error();
        if (Status s = sync_file(fd.get(), path); !s) return s.error();
    }
    if (Status s = fsync_dir(tmp_dir_); !s) return s.error();
    // The commit point: one rename moves the complete folder into takes/.
    if (!io_fault::proceed(io_fault::Op::kRename, final_dir_.c_str()) ||
        ::rename(tmp_dir_.c_str(), final_dir_.c_str()) != 0)
        return errno_error("cannot commit take into", final_dir_);
    done_ = true;
    settle(path_bytes(final_dir_));
    if (Status s = fsync_dir(takes_dir_); !s) return s.error();
    const std::size_t slash = tmp_dir_.find_last_of('/');
    if (Status s = fsync_dir(tmp_dir_.substr(0, slash)); !s) return s.error();
    return id_;
}

std::string utc_timestamp_now() {
    timespec ts{};
    ::clock_gettime(CLOCK_REALTIME, &ts);
    std::tm tm{};
    ::gmtime_r(&ts.tv_sec, &tm);
    char buf[40];
    const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
    std::snprintf(buf + n, sizeof buf - n, ".%03ldZ", ts.tv_nsec / 1000000);
    return buf;
}

}  // namespace easecam::store
