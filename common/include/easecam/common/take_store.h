// The take store: one folder per take, written so that a crash or power cut at any moment leaves
// either the whole take or none, every file checksummed and verified on read, take ids never
// reused, and a space budget that refuses a new take rather than delete an old one.
//
// The device (easecamd) and the host tool's library use the same on-disk format; it is
// specified in docs/take-store.md. In short:
//
//   ROOT/STORE                 "easecam-take-store 1" (format marker)
//   ROOT/LOCK                  flock()ed by the one process that writes
//   ROOT/next-id               next take id, never decreases
//   ROOT/takes/take-000042/    a committed take: MANIFEST, analysis.json, frames.y4m
//   ROOT/tmp/                  takes being written (removed on open: never committed)
//   ROOT/trash/                takes being removed
//
// Writing a take: TakeStore::begin_take() -> TakeWriter (frames streamed as they come, other
// files whole) -> TakeWriter::commit(), which writes the MANIFEST (size and CRC-32 of each
// file), fsyncs everything and renames the folder into takes/ (the commit point).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/algo/analysis.h"
#include "easecam/common/expected.h"
#include "easecam/common/fd.h"
#include "easecam/common/y4m.h"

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

// Frames lost by the camera (sequence-number gaps): `count` frames were missing just before
// stored frame `before_frame`.
struct DropEvent {
    int32_t before_frame = 0;
    int32_t count = 0;
};

// The "take" object of analysis.json: what the device knew about the take.
struct TakeMeta {
    TakeId id = 0;
    std::string time_utc;       // start of recording, ISO 8601 UTC ("2024-05-01T12:00:00.250Z")
    int width = 0;
    int height = 0;
    int fps_num = 0;            // frame rate granted by the camera, fps_num / fps_den Hz
    int fps_den = 1;
    int32_t frames = 0;         // frames stored (frames.y4m)
    int32_t drops = 0;          // frames the camera lost during the take (sum of drop_events)
    std::vector<DropEvent> drop_events;
    bool rejected = false;      // the designer's long press: "not this one"
    std::string stop_reason;    // button, max_length, camera_end, camera_lost, host, shutdown
    std::string camera;         // the source, e.g. "v4l2:/dev/video0", "recorded:gesture.y4m"
    std::string firmware;       // easecamd version
    int64_t recording_ms = 0;   // wall time from first to last frame
    int64_t analysis_ms = 0;    // time analyse_take() took
    nlohmann::json config = nlohmann::json::object();  // configuration in force (key: value)
};

nlohmann::json meta_to_json(const TakeMeta& meta);
Expected<TakeMeta> meta_from_json(const nlohmann::json& j, const std::string& where);

// analysis.json: the object of easecam::analysis_to_json() plus {"take": meta}.
nlohmann::json make_analysis_document(nlohmann::json analysis, const TakeMeta& meta);
// The one serialisation of a document on disk (compact JSON and a newline).
std::string dump_document(const nlohmann::json& document);
// The inverse of easecam::analysis_to_json() for what algo/ needs (speed, marker, offset,
// segment, gestures, timing): exact, since every value is a q8 or q30 fraction.
Status analysis_from_json(const nlohmann::json& j, algo::TakeAnalysis& out);

// ---- MANIFEST -------------------------------------------------------------------------------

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
// File names a take may hold: [a-z0-9._-], 1..64 characters, not starting with a dot.
bool valid_file_name(std::string_view name);

// ---- reading --------------------------------------------------------------------------------

enum class Verify {
    kMetadata,  // MANIFEST and analysis.json checksummed; other files checked by size only
    kAll,       // every file checksummed (reads the frames)
};

struct StoredTake {
    std::string dir;
    Manifest manifest;
    TakeMeta meta;
    nlohmann::json document;  // the whole analysis.json (take object included)
    // Where each manifest file was found: "DIR/NAME", or "DIR/NAME.new" while an interrupted
    // update is pending (read-only readers see the new version before a writer repairs it).
    std::vector<std::pair<std::string, std::string>> paths;

    bool has_frames() const { return manifest.find(kFramesFile) != nullptr; }
    // Path of a file of the take as verified ("" when the take has no such file).
    std::string file_path(std::string_view name) const;
};

// Reads and verifies one take folder, inside a store or anywhere else (a copy, a pulled take).
// Errors name the folder and the file: "take-000042/frames.y4m: checksum mismatch ...".
Expected<StoredTake> read_take_dir(const std::string& dir, Verify verify);

// ---- the store ------------------------------------------------------------------------------

struct StoreOptions {
    bool read_only = false;        // no lock, no repair, no writes (inspection, easecam show)
    bool create = true;            // create the store if ROOT has none (ignored when read-only)
    uint64_t budget_bytes = 0;     // most the store may hold; 0 = limited by the filesystem only
    uint64_t min_free_bytes = 8ull << 20;  // filesystem space always left free
};

struct SpaceInfo {
    // The store's files: STORE, LOCK, next-id, takes/, tmp/, trash/ (not what others put beside
    // them under ROOT, e.g. a library's partial/ downloads). A running total, kept by the store
    // that writes (walked once at open, after repair); a read-only store walks each time.
    uint64_t used_bytes = 0;
    uint64_t budget_bytes = 0;     // 0 = none
    uint64_t fs_free_bytes = 0;    // free space of the filesystem for unprivileged users
    uint64_t available_bytes = 0;  // what a new take may use
};

class TakeWriter;

class TakeStore {
public:
    // Opens (and unless read-only: locks, creates, repairs) the store at `root`. Repair removes
    // uncommitted takes and finishes or undoes an interrupted update; recovery_log() says what.
    static Expected<TakeStore> open(const std::string& root, const StoreOptions& options = {});

    const std::string& root() const { return root_; }
    const StoreOptions& options() const { return options_; }
    std::string take_path(TakeId id) const;
    bool contains(TakeId id) const;
    // Committed takes, ascending.
    Expected<std::vector<TakeId>> list() const;
    Expected<StoredTake> read(TakeId id, Verify verify) const;
    // The id the next take will get (never one used before in this store).
    TakeId next_id() const { return next_id_; }

    // O(1) in a store open for writing (no walk of the store: the soak's time per take).
    Expected<SpaceInfo> space() const;
    // An error ("storage full: ...") when a take of `bytes` would not fit.
    Status check_space(uint64_t bytes) const;

    // Starts a new take with a fresh id; `reserve_bytes` is the most it will write (checked
    // against the space now and enforced while writing).
    Expected<TakeWriter> begin_take(uint64_t reserve_bytes);
    // Starts a take that keeps a given id (a copy pulled from a device into a library). Fails
    // if the store already holds that id.
    Expected<TakeWriter> begin_import(TakeId id, uint64_t reserve_bytes);

    // Replaces (or adds) whole files of a committed take, crash-safely: each "NAME.new" is
    // written and synced, then the MANIFEST is replaced (the commit point), then the files are
    // renamed into place. A reader never sees a take that fails verification.
    Status replace_files(TakeId id, const std::vector<std::pair<std::string, std::string>>& files);
    // The same with each file's content copied from a regular file (name, source path),
    // streamed: a library adding a take's frames.y4m never holds it in memory.
    Status replace_files_from(TakeId id, const std::vector<std::pair<std::string, std::string>>& sources);
    // Sets the "rejected" flag in the take's analysis.json (through replace_files).
    Status set_rejected(TakeId id, bool rejected);
    // Removes a take (it disappears atomically, then its files are deleted).
    Status remove(TakeId id);

    const std::vector<std::string>& recovery_log() const { return recovery_log_; }

    // Walks the store's files and sums their sizes (what the running total must equal when no
    // take is being written).
    uint64_t measure_used_bytes() const;

private:
    TakeStore() = default;
    Status repair();
    Expected<TakeWriter> begin(TakeId id, uint64_t reserve_bytes);
    // replace_files' steps; `write` fills file i (of `names`) on fd and returns its entry.
    using WriteNewFile = std::function<Expected<ManifestEntry>(std::size_t i, int fd, const std::string& path)>;
    Status replace_files_with(TakeId id, const std::vector<std::string>& names, const WriteNewFile& write);
    Status write_next_id(uint64_t next);
    std::string root_;
    StoreOptions options_;
    UniqueFd lock_;
    // Bytes of the store's files, shared with its writers (they add what they write, on their
    // thread); null when read-only.
    std::shared_ptr<std::atomic<uint64_t>> used_bytes_;
    TakeId next_id_ = 1;
    std::vector<std::string> recovery_log_;
};

// A take being written, in ROOT/tmp/. Must not outlive its store. Destroying it without
// commit() removes the partial take.
class TakeWriter {
public:
    TakeWriter(TakeWriter&& other) noexcept;
    TakeWriter& operator=(TakeWriter&& other) noexcept;
    TakeWriter(const TakeWriter&) = delete;
    TakeWriter& operator=(const TakeWriter&) = delete;
    ~TakeWriter();

    TakeId id() const { return id_; }
    const std::string& dir() const { return tmp_dir_; }

    // frames.y4m, written frame by frame. write_frame() allocates nothing.
    Status start_frames(const media::Y4mInfo& info);
    Status write_frame(std::span<const uint8_t> luma);
    Status finish_frames();  // flushes and fsyncs; frames_path() can then be read back
    std::string frames_path() const;
    int32_t frames_written() const { return frames_written_; }
    uint64_t bytes_written() const { return bytes_written_; }

    // Any other file of the take, whole or in pieces (a copy arriving in chunks).
    Status write_file(std::string_view name, std::string_view bytes);
    Status append_file(std::string_view name, std::string_view bytes);

    // Manifest, fsyncs, rename into takes/. Afterwards the writer is spent.
    Expected<TakeId> commit();
    // Removes the partial take now.
    void abandon();

private:
    friend class TakeStore;
    TakeWriter() = default;
    Status charge(uint64_t bytes);
    // Replaces what this take added to the store's total (bytes_written_, its reservation's
    // count) by what its folder holds now (`on_disk_bytes`), once.
    void settle(uint64_t on_disk_bytes);
    std::shared_ptr<std::atomic<uint64_t>> used_bytes_;
    TakeId id_ = 0;
    std::string tmp_dir_;
    std::string final_dir_;
    std::string takes_dir_;
    uint64_t reserve_bytes_ = 0;
    uint64_t bytes_written_ = 0;
    uint64_t frame_bytes_ = 0;  // one FRAME record of frames.y4m
    int32_t frames_written_ = 0;
    std::optional<media::Y4mWriter> frames_;
    bool frames_finished_ = false;
    bool done_ = false;
};

// Wall-clock time as the store writes it ("2024-05-01T12:00:00.250Z").
std::string utc_timestamp_now();

}  // namespace easecam::store
