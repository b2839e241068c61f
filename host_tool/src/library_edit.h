// Changes to a take in a take store (the operator's library, or any store) that the command
// line and the web page (`easecam serve`) make through the same functions: re-cutting a take's
// segment (`easecam cut`) and removing a take (`easecam rm --local`). Both go through the
// store's own crash-safe writers (docs/take-store.md), so the take is whole at every instant.
#pragma once

#include <optional>
#include <string>

#include "easecam/common/expected.h"
#include "easecam/common/take_store.h"
#include "take_input.h"

namespace easecam::host {

// A take of a store: the store's root folder and the take's id.
struct StoreTake {
    std::string root;
    store::TakeId id = 0;
};

// Where a TAKE argument that names a stored take lives: a take id looked up in `library`
// (empty: the default library), or a folder ROOT/takes/take-N of a store. Anything else (an
// analysis JSON, a curve, a copied folder outside a store) is an error saying so.
Expected<StoreTake> locate_store_take(const std::string& arg, const std::string& library);

// Why a change failed, for an exit code or an HTTP status: the request (a segment outside the
// take, a take without speeds), no such take, the store in use by another program, or the
// system (a write that failed).
enum class EditFailure { none, bad_input, not_found, busy, failed };

struct CutResult {
    std::optional<FrameSpan> before;  // the segment the take had (none: no gesture was found)
    FrameSpan after;
    TimingCurve timing;               // the new p(i), algo/'s integer maths on the stored speeds
    double offset_px_per_frame = 0;   // the rest offset used (the take's own)
};

// Re-cuts a take: its timing curve recomputed for frames ts..te with the take's rest offset, as
// `easecam curve --ts --te` derives it, written into its analysis.json ("segment", "timing")
// through TakeStore::replace_files. A segment outside the take's frames, a take without a
// speed series, or a store in use by another process is an error and nothing changes.
// `why` (when given) says which kind of failure an error is.
Expected<CutResult> cut_take(store::TakeStore& store, store::TakeId id, FrameSpan segment,
                             EditFailure* why = nullptr);
// The same, opening the store at `root` for writing for just this change.
Expected<CutResult> cut_take(const std::string& root, store::TakeId id, FrameSpan segment,
                             EditFailure* why = nullptr);

// analysis.json's key that a cut adds: {"recorded_analysis": {size, crc32}, "recorded_segment"},
// the file as it was recorded (and its segment), kept across later cuts.
inline constexpr const char* kRecutKey = "recut";
// Whether a device's analysis.json of `size` and `crc32` is the one this re-cut `document` was
// cut from: then the library's copy is complete, not out of date (TakeLibrary::check).
bool is_recorded_analysis(const nlohmann::json& document, uint64_t size, uint32_t crc32);

// Removes a take from the store at `root` (TakeStore::remove: it disappears atomically).
Status remove_take(const std::string& root, store::TakeId id, EditFailure* why = nullptr);

}  // namespace easecam::host
