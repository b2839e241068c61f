// The operator's take library: a take store (docs/take-store.md) on the PC that `easecam pull`
// fills from the appliance. A pull downloads each file by offset into LIBRARY/partial/ (so a
// broken transfer resumes where it stopped, even in the next run), checks its size and CRC-32
// against what the device reported, then imports the take with the store's own writer (same
// folder, same MANIFEST as on the device) and verifies it once more.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "easecam/common/expected.h"
#include "easecam/common/take_store.h"
#include "link_client.h"
#include "link_options.h"

namespace easecam::host {

struct PullProgress {
    uint32_t take_id = 0;
    std::string file;
    uint64_t file_done = 0;
    uint64_t file_size = 0;
    uint64_t bytes_done = 0;   // this run, all takes
    uint64_t bytes_total = 0;  // this run, all takes (what is still to fetch)
    std::size_t take_index = 0;
    std::size_t take_count = 0;
};

struct PullOptions {
    bool frames = false;            // also frames.y4m
    bool include_rejected = false;  // --all: takes the designer rejected too
    std::vector<uint32_t> ids;      // only these (empty: every take on the device)
    std::function<void(const PullProgress&)> progress;
    std::function<void(const std::string&)> note;  // one line per take done, or per repair
};

struct PullReport {
    std::vector<uint32_t> pulled;       // new in the library, or updated
    std::vector<uint32_t> repaired;     // the local copy was corrupt and was pulled again
    std::vector<uint32_t> up_to_date;
    std::vector<uint32_t> skipped_rejected;
    uint64_t bytes = 0;                 // file bytes fetched this run
};

// Why a local copy needs work (or does not).
struct LocalCheck {
    enum class State { kMissing, kComplete, kNeedsFiles, kCorrupt, kDifferentTake };
    State state = State::kMissing;
    std::vector<std::string> fetch;  // files to fetch
    std::string why;                 // for kCorrupt / kDifferentTake
};

class TakeLibrary {
public:
    // Opens (creating if needed) the library at `dir`; fails if another easecam holds it.
    static Expected<TakeLibrary> open(const std::string& dir);

    const std::string& dir() const { return dir_; }
    store::TakeStore& store() { return store_; }
    LocalCheck check(const TakeDetails& remote, bool want_frames) const;
    Expected<PullReport> pull(Client& client, const PullOptions& options);

private:
    explicit TakeLibrary(std::string dir, store::TakeStore store) : dir_(std::move(dir)), store_(std::move(store)) {}
    Status fetch_file(Client& client, const TakeDetails& remote, const RemoteFile& file, PullProgress& progress,
                      const PullOptions& options, uint64_t& fetched);
    Status install(const TakeDetails& remote, const LocalCheck& local);
    // Before any download: an error saying how much space the pull needs when the disk lacks it.
    Status check_free_space(uint64_t install_bytes, uint64_t largest_download) const;
    // Removes partial/take-N/ downloads that this pull does not resume and no later one needs.
    Status clean_partial(Client& client, const std::vector<TakeRow>& rows,
                         const std::vector<std::pair<TakeDetails, LocalCheck>>& work, const PullOptions& options);
    std::string partial_dir(uint32_t id) const;

    std::string dir_;
    store::TakeStore store_;
    // Chunk size follows the line: over a window of reads, halved when fewer than half got
    // through at the first try, doubled when nearly all did.
    uint16_t chunk_ = 1024;
    int window_reads_ = 0;
    int window_clean_ = 0;
};

// What a library holds of a device's take (for `easecam list`): the take complete (frames too,
// if the device kept them), the take without its frames, a copy that no longer verifies, or
// another recording under the same id (another appliance's take).
enum class LibraryState { kAbsent, kPulled, kPulledWithoutFrames, kDamaged, kOtherTake };
LibraryState library_state(const std::string& library_dir, const TakeRow& row);
// list's words for it (its notes and its JSON "library"): "pulled", "pulled-without-frames",
// "library-copy-damaged", "library-has-other-take", "absent".
const char* library_state_name(LibraryState state);

}  // namespace easecam::host
