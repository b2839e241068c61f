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
//
// This header is the store (opening, repair, reading, replacing, removal, space) and includes
// its parts: take_format.h (names, limits), analysis_json.h (analysis.json both directions),
// take_manifest.h (MANIFEST) and take_writer.h (a take being written).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/common/analysis_json.h"
#include "easecam/common/expected.h"
#include "easecam/common/fd.h"
#include "easecam/common/take_format.h"
#include "easecam/common/take_manifest.h"
#include "easecam/common/take_writer.h"

namespace easecam::store {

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

}  // namespace easecam::store
