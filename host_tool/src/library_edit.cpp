#include "library_edit.h"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "take_timing.h"

namespace easecam::host {

namespace fs = std::filesystem;

Expected<StoreTake> locate_store_take(const std::string& arg, const std::string& library) {
    auto resolved = resolve_take_argument(arg, library);
    if (!resolved) return resolved.error();
    fs::path dir = fs::absolute(fs::path(*resolved)).lexically_normal();
    if (!dir.has_filename()) dir = dir.parent_path();  // "takes/take-000001/"
    std::error_code ec;
    const auto id = store::parse_take_dir_name(dir.filename().string());
    const fs::path root = dir.parent_path().parent_path();
    if (!id || !fs::is_directory(dir, ec) || dir.parent_path().filename() != "takes" ||
        !fs::is_regular_file(root / "STORE", ec))
        return make_error("'" + arg + "' is not a take of a library or take store (give a take id, or a folder "
                          "STORE/takes/take-N): the change is made to the stored take itself");
    return StoreTake{root.string(), *id};
}

namespace {

Error failure(EditFailure* why, EditFailure kind, Error error) {
    if (why) *why = kind;
    return error;
}

// Opens the store for writing, for one change.
Expected<store::TakeStore> open_for_change(const std::string& root, EditFailure* why) {
    store::StoreOptions options;
    options.create = false;
    auto store = store::TakeStore::open(root, options);
    if (!store)
        return failure(why,
                       store.error().message.find("in use by another process") != std::string::npos ? EditFailure::busy
                                                                                                  : EditFailure::failed,
                       store.error());
    return store;
}

}  // namespace

bool is_recorded_analysis(const nlohmann::json& document, uint64_t size, uint32_t crc32) {
    const nlohmann::json* recut = document.contains(kRecutKey) ? &document[kRecutKey] : nullptr;
    if (!recut || !recut->is_object() || !recut->contains("recorded_analysis")) return false;
    const nlohmann::json& r = (*recut)["recorded_analysis"];
    char crc[9];
    std::snprintf(crc, sizeof crc, "%08x", crc32);
    return r.is_object() && r.value("size", uint64_t{0}) == size && r.value("crc32", std::string()) == crc;
}

Expected<CutResult> cut_take(store::TakeStore& store, store::TakeId id, FrameSpan segment, EditFailure* why) {
    if (why) *why = EditFailure::none;
    if (!store.contains(id))
        return failure(why, EditFailure::not_found,
                       make_error("the store " + store.root() + " has no " + store::take_dir_name(id)));
    auto stored = store.read(id, store::Verify::kMetadata);
    if (!stored) return failure(why, EditFailure::failed, stored.error());
    nlohmann::json doc = std::move(stored->document);
    const std::string where = stored->file_path(store::kAnalysisFile);
    auto take = take_from_analysis(doc, where);
    if (!take) return failure(why, EditFailure::failed, take.error());
    auto timing = recompute_timing(*take, std::nullopt, segment, std::nullopt);
    if (!timing) return failure(why, EditFailure::bad_input, timing.error());
    CutResult result{take->segment, timing->segment, timing->p, timing->offset_px_per_frame};
    // The analysis as recorded (the first cut keeps it): `pull` compares the device's file with
    // it, so the re-cut copy counts as complete rather than being fetched over.
    if (!doc.contains(kRecutKey)) {
        const store::ManifestEntry* recorded = stored->manifest.find(store::kAnalysisFile);
        if (!recorded) return failure(why, EditFailure::failed, make_error(where + ": the MANIFEST lists no analysis.json"));
        char crc[9];
        std::snprintf(crc, sizeof crc, "%08x", recorded->crc32);
        doc[kRecutKey] = {{"recorded_analysis", {{"size", recorded->size}, {"crc32", crc}}},
                          {"recorded_segment", doc.value("segment", nlohmann::json(nullptr))}};
    }
    doc["segment"] = {{"ts", result.after.ts}, {"te", result.after.te}};
    doc["timing"] = result.timing;
    // The document must read back as the firmware's integers (q30 values) before it replaces
    // the take's: a failure here leaves the take as it was.
    auto check = std::make_unique<algo::TakeAnalysis>();  // ~100 kB: not on a server thread's stack
    if (Status s = store::analysis_from_json(doc, *check); !s)
        return failure(why, EditFailure::failed,
                       make_error(where + ": the re-cut analysis does not read back (" + s.error().message +
                                  "); nothing changed"));
    if (Status s = store.replace_files(id, {{std::string(store::kAnalysisFile), store::dump_document(doc)}}); !s)
        return failure(why, EditFailure::failed, s.error());
    return result;
}

Expected<CutResult> cut_take(const std::string& root, store::TakeId id, FrameSpan segment, EditFailure* why) {
    auto store = open_for_change(root, why);
    if (!store) return store.error();
    return cut_take(*store, id, segment, why);
}

Status remove_take(const std::string& root, store::TakeId id, EditFailure* why) {
    if (why) *why = EditFailure::none;
    auto store = open_for_change(root, why);
    if (!store) return store.error();
    if (!store->contains(id))
        return failure(why, EditFailure::not_found, make_error("the store " + root + " has no " + store::take_dir_name(id)));
    if (Status s = store->remove(id); !s) return failure(why, EditFailure::failed, s.error());
    return {};
}

}  // namespace easecam::host
