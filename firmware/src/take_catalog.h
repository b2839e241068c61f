// The link's view of the device's take store (TakeCatalog over easecam::store::TakeStore).
// refresh() reads the store and keeps, per committed take, its summary, file list and series
// in memory, so that answering a request reads nothing but the bytes of a file (through one
// cached descriptor). refresh() allocates; the firmware calls it when takes change (a take
// committed, its rejected flag set), the catalog itself after a delete, never per request.
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

#include "easecam/common/expected.h"
#include "easecam/common/fd.h"
#include "easecam/common/take_store.h"
#include "link_server.h"

namespace easecam::algo {
struct TakeAnalysis;
}

namespace easecam::firmware {

class StoreCatalog final : public TakeCatalog {
public:
    explicit StoreCatalog(store::TakeStore& store);
    ~StoreCatalog();
    StoreCatalog(const StoreCatalog&) = delete;
    StoreCatalog& operator=(const StoreCatalog&) = delete;

    // Loads takes that are new or whose MANIFEST changed, forgets removed ones, updates the
    // space figures. A take that fails to load is left out and named in problems().
    Status refresh();
    // Only the space figures (cheap enough for a periodic call while recording).
    void refresh_space();
    const std::vector<std::string>& problems() const { return problems_; }

    uint32_t take_count() const override;
    const CatalogTake* take_at(uint32_t index) const override;
    const CatalogTake* find(uint32_t id) const override;
    bool series(uint32_t id, protocol::SeriesKind kind, std::span<const int32_t>& values) const override;
    protocol::ErrorCode read_file(uint32_t id, std::string_view name, uint64_t offset, std::span<uint8_t> out,
                                  uint64_t& total, std::size_t& got, ErrorText& why) override;
    protocol::ErrorCode remove(uint32_t id, ErrorText& why) override;
    // Asked of the store at each call (cheap: a counter and a statvfs), so INFO never shows the
    // figures of the last refresh when the disk has filled since; the last ones if that fails.
    StorageSpace space() const override;

private:
    struct Entry;
    Expected<std::unique_ptr<Entry>> load(store::TakeId id);
    Entry* entry(uint32_t id) const;

    store::TakeStore& store_;
    std::vector<std::unique_ptr<Entry>> entries_;  // ascending id; pointers keep views stable
    std::unique_ptr<algo::TakeAnalysis> scratch_;  // ~150 KB, parsed into per take on load
    std::vector<std::string> problems_;
    StorageSpace space_;
    UniqueFd open_fd_;  // the file last read, so sequential reads cost one pread each
    uint32_t open_id_ = 0;
    std::size_t open_file_ = 0;
};

// The sparkline of TakeSummary: speed in `out.size()` equal bins of the take (fewer when the
// take has fewer frames), each the bin's largest speed scaled so that `peak_q8` is 255.
// Returns the bins written. Undefined speeds (kUndefinedSpeed) count as 0.
std::size_t make_sparkline(std::span<const int32_t> speed_q8, int32_t peak_q8, std::span<uint8_t> out);

}  // namespace easecam::firmware
