// easecam show TAKE_DIR: one stored take (the device's store or the host's library share the
// format, docs/take-store.md), verified file by file, printed as a summary or as the JSON of
// `easecam extract --json` plus the take's metadata under "take".
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "easecam/common/analysis_json.h"
#include "easecam/common/take_store.h"
#include "host_io.h"
#include "host_paths.h"
#include "take_input.h"
#include "sparkline.h"

namespace easecam::host {

namespace {

struct ShowArgs {
    std::string dir;
    std::string library;  // where a take id is looked up (-L)
    bool json = false;
    bool quick = false;
};

void print_take(const store::StoredTake& t, const algo::TakeAnalysis& a) {
    const store::TakeMeta& m = t.meta;
    const double fps = m.fps_den > 0 ? static_cast<double>(m.fps_num) / m.fps_den : 0;
    std::printf("take %u%s, recorded %s\n", m.id, m.rejected ? " (rejected)" : "", m.time_utc.c_str());
    std::printf("frames: %d at %dx%d, %.3f fps (%.2f s), stopped by %s", m.frames, m.width, m.height, fps,
                fps > 0 ? m.frames / fps : 0.0, m.stop_reason.c_str());
    if (m.drops > 0) std::printf(", %d frames lost by the camera", m.drops);
    std::printf("\ncamera: %s, firmware %s, analysis %lld ms\n", m.camera.c_str(), m.firmware.c_str(),
                static_cast<long long>(m.analysis_ms));
    if (t.document["take"].contains("analysis_error"))
        std::printf("analysis error: %s\n", t.document["take"]["analysis_error"].get<std::string>().c_str());
    std::printf("speed  %s\n", sparkline(a).c_str());
    std::printf("rest offset: %.3f px/frame (%s)\n", q8_to_double(a.offset_q8), a.offset_automatic ? "automatic" : "given");
    if (a.segment_found) {
        std::printf("segment: frames %d..%d (%d frames)\n", a.segment.ts, a.segment.te, a.segment.frames());
        std::printf("timing p(i), i = 1..%d:", a.timing_count);
        for (int i = 0; i < a.timing_count; ++i)
            std::printf("%s%.4f", i % 10 == 0 ? "\n  " : " ", q30_to_double(a.timing_q30[static_cast<std::size_t>(i)]));
        std::printf("\n");
    } else {
        std::printf("segment: none (no gesture rises clearly above rest)\n");
    }
    std::printf("files: ");
    for (std::size_t i = 0; i < t.manifest.files.size(); ++i)
        std::printf("%s%s (%llu bytes)", i ? ", " : "", t.manifest.files[i].name.c_str(),
                    static_cast<unsigned long long>(t.manifest.files[i].size));
    std::printf(" — checksums verified\n");
}

int run_show(const ShowArgs& args) {
    auto dir = resolve_take_argument(args.dir, args.library);
    if (!dir) return report_error("show", dir.error().message, kExitUsage);
    auto take = store::read_take_dir(*dir, args.quick ? store::Verify::kMetadata : store::Verify::kAll);
    if (!take) {
        // Not a take at all is bad input; a take that fails verification is a failed check.
        const bool not_a_take = take.error().code == Error::Code::kNotATake;
        return report_error("show", take.error().message, not_a_take ? kExitUsage : kExitFailure);
    }
    if (args.json) {
        std::printf("%s\n", take->document.dump().c_str());
        return kExitOk;
    }
    auto analysis = std::make_unique<algo::TakeAnalysis>();
    if (Status s = store::analysis_from_json(take->document, *analysis); !s) {
        return report_error("show", take->file_path(store::kAnalysisFile) + ": " + s.error().message);
    }
    print_take(take.value(), *analysis);
    return kExitOk;
}

}  // namespace

void register_show(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<ShowArgs>();
    CLI::App* cmd = app.add_subcommand(
        "show", "Show one stored take (a folder of the device's store or the local library), verified");
    cmd->add_option("take_dir", args->dir, "Take folder, e.g. STORE/takes/take-000042, or a take id in the library (42)")
        ->required();
    add_library_option(*cmd, args->library, kTakeLibraryHelp);
    cmd->add_flag("--json", args->json,
                  "Print the take's analysis.json: the keys of 'easecam extract --json' plus \"take\" (metadata)");
    cmd->add_flag("--quick", args->quick, "Check the frames' size only, not their checksum");
    cmd->callback([args, &result] { result.exit_code = run_show(*args); });
}

}  // namespace easecam::host
