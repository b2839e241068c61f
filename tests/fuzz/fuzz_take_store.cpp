// Fuzz targets: the take store's reader. A pulled take comes from a device (untrusted), so
// everything `easecam show` does with one is exercised: the MANIFEST parser, and analysis.json
// through read_take_dir(), analysis_from_json() and printing the document again.
#include <sys/stat.h>
#include <zlib.h>

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "easecam/common/take_store.h"
#include "fuzz_support.h"
#include "fuzz_targets.h"

namespace easecam::fuzz {

int take_manifest(const uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    std::string text(as_text(data + 1, size - 1));
    if (data[0] & 1) {
        // A correct end line, so that what follows the checksum check is reached as well.
        if (!text.empty() && text.back() != '\n') text += '\n';
        const auto crc = static_cast<uint32_t>(
            ::crc32(0L, reinterpret_cast<const Bytef*>(text.data()), static_cast<uInt>(text.size())));
        char line[32];
        std::snprintf(line, sizeof line, "end crc32 %08x\n", crc);
        text += line;
    }
    auto m = store::parse_manifest(text, "MANIFEST");
    if (m) {
        // What the parser accepts, the formatter writes back and it parses again, the same.
        auto again = store::parse_manifest(store::format_manifest(m.value()), "MANIFEST");
        if (!again || again->id != m->id || again->files.size() != m->files.size()) __builtin_trap();
        for (const store::ManifestEntry& e : m->files) {
            const store::ManifestEntry* f = again->find(e.name);
            if (!f || f->size != e.size || f->crc32 != e.crc32) __builtin_trap();
        }
    }
    return 0;
}

int take_analysis(const uint8_t* data, std::size_t size) {
    static const std::string take = [] {
        const std::string d = scratch_dir() + "/take-000001";
        ::mkdir(d.c_str(), 0755);
        return std::string("take-000001");
    }();
    // analysis.json is the input; its MANIFEST is made to match, so the parser gets to it.
    const std::string analysis = put_file(take + "/analysis.json", as_text(data, size));
    auto entry = store::checksum_file(analysis, store::kAnalysisFile);
    if (!entry) return 0;
    store::Manifest manifest;
    manifest.id = 1;
    manifest.files.push_back(entry.value());
    put_file(take + "/MANIFEST", store::format_manifest(manifest));

    auto stored = store::read_take_dir(scratch_dir() + "/" + take, store::Verify::kAll);
    if (!stored) return 0;
    static const auto result = std::make_unique<algo::TakeAnalysis>();
    (void)store::analysis_from_json(stored->document, *result);
    (void)store::meta_to_json(stored->meta).dump();
    (void)store::dump_document(stored->document);  // `easecam show --json` prints it again
    return 0;
}

}  // namespace easecam::fuzz
