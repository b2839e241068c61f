// easecam extract VIDEO.y4m: the offline analysis, the same algo/ code the appliance runs.
#include <cstdio>
#include <cstdlib>
#include <memory>

#include <fmt/format.h>

#include "commands.h"
#include "easecam/algo/analysis.h"
#include "easecam/common/analysis_json.h"
#include "easecam/common/band_workers.h"
#include "easecam/common/y4m.h"
#include "engine_options.h"
#include "host_io.h"
#include "text_format.h"

namespace easecam::host {

namespace {

struct ExtractArgs {
    std::string video;
    bool json = false;
    std::string output;
    EngineOptions engine;
};

void print_summary(std::FILE* out, const std::string& path, const media::Y4mInfo& info,
                   const algo::TakeAnalysis& a) {
    std::fprintf(out, "%s: %dx%d, %.3f fps, %d frames (%.2f s)\n", path.c_str(), info.width, info.height,
                 info.fps(), a.frames, a.frames / info.fps());
    if (a.marker_automatic) {
        if (a.marker_frame >= 0)
            std::fprintf(out, "marker: placed automatically at (%.1f, %.1f), motion starts near frame %d\n",
                         q8_to_double(a.marker[0].x_q8), q8_to_double(a.marker[0].y_q8), a.marker_frame);
        else
            std::fprintf(out, "marker: no coherent motion found; window left at the image centre\n");
    }
    double peak = 0;
    for (int t = 0; t < a.frames; ++t)
        if (a.speed_valid[static_cast<std::size_t>(t)] && q8_to_double(a.speed_q8[static_cast<std::size_t>(t)]) > peak)
            peak = q8_to_double(a.speed_q8[static_cast<std::size_t>(t)]);
    std::fprintf(out, "speed: peak %.2f px/frame, rest offset %.3f px/frame (%s)\n", peak, q8_to_double(a.offset_q8),
                 a.offset_automatic ? "automatic" : "given");
    std::fprintf(out, "speed  %s\n", sparkline(a).c_str());
    if (!a.segment_found) {
        std::fprintf(out, "segment: none (no gesture rises clearly above rest)\n");
        return;
    }
    std::fprintf(out, "segment: frames %d..%d (%d frames, %.2f s)%s\n", a.segment.ts, a.segment.te,
                 a.segment.frames(), a.segment.frames() / info.fps(),
                 a.gesture_count > 1 ? " — the largest of several gestures" : "");
    std::fprintf(out, "timing p(i), i = 1..%d:\n", a.timing_count);
    for (int i = 0; i < a.timing_count; ++i)
        std::fprintf(out, "%s%.4f", i % 10 == 0 ? (i ? "\n  " : "  ") : " ", q30_to_double(a.timing_q30[static_cast<std::size_t>(i)]));
    std::fprintf(out, "\n");
}

std::string summary_text(const std::string& path, const media::Y4mInfo& info, const algo::TakeAnalysis& a) {
    char* buf = nullptr;
    std::size_t len = 0;
    std::FILE* f = ::open_memstream(&buf, &len);
    if (!f) return {};
    print_summary(f, path, info, a);
    std::fclose(f);
    std::string text(buf, len);
    std::free(buf);
    return text;
}

int run_extract(const ExtractArgs& args) {
    auto source = media::Y4mFileSource::open(args.video);
    if (!source) {
        return report_error("extract", source.error().message, kExitUsage);
    }
    const media::Y4mInfo info = source->info();
    auto config = make_analysis_config(args.engine, info.width, info.height);
    if (!config) {
        return report_error("extract", config.error().message, kExitUsage);
    }
    if (source->frame_count() < algo::kStackFrames) {
        return report_error("extract", fmt::format("'{}' has {} frames; at least {} are needed", args.video,
                                                   source->frame_count(), algo::kStackFrames),
                            kExitUsage);
    }
    if (config->segment_given && config->segment.te >= source->frame_count()) {
        return report_error("extract", fmt::format("--te {} is past the last frame ({})", config->segment.te,
                                                   source->frame_count() - 1),
                            kExitUsage);
    }
    auto engine = std::make_unique<algo::SpeedEngine>();
    auto analysis = std::make_unique<algo::TakeAnalysis>();
    BandWorkers workers(BandWorkers::resolve(args.engine.threads));
    engine->set_band_runner(&workers);
    // The dense evaluation's storage (25 MB at the default capacity) only where it is used.
    std::unique_ptr<algo::DenseFlowStorage> dense;
    if (!algo::uses_patch_flow(config->engine)) {
        dense = std::make_unique<algo::DenseFlowStorage>();
        engine->set_dense_storage(dense.get());
    }
    if (algo::Status s = algo::analyse_take(*engine, source.value(), config.value(), *analysis); !s) {
        const std::string detail = source->last_error().empty() ? "" : " (" + source->last_error() + ")";
        report_error("extract", s.message() + detail);
        // A corrupt or truncated file is bad input like any other (2); an I/O error is not (1).
        const bool io = s.code() == algo::StatusCode::kSourceFailed && !source->last_error_is_bad_data();
        return io ? kExitFailure : kExitUsage;
    }
    const StreamFacts facts{info.fps(), info.width, info.height};
    const std::string text = args.json ? analysis_to_json(*analysis, config->engine, facts).dump() + "\n"
                                       : summary_text(args.video, info, *analysis);
    // -o goes through the host's one writer: a regular file replaced whole, a device or FIFO
    // written in place (never replaced by a file).
    if (Status st = write_output(args.output.empty() ? "-" : args.output, text); !st) {
        return report_error("extract", st.error().message);
    }
    return kExitOk;
}

}  // namespace

void register_extract(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<ExtractArgs>();
    CLI::App* cmd = app.add_subcommand("extract", "Analyse a gesture video (Y4M) offline: speed, marker, segment, timing curve");
    cmd->add_option("video", args->video, "YUV4MPEG2 file (8-bit mono, or the luma of 4:2:0/4:2:2/4:4:4)")->required();
    cmd->add_flag("--json", args->json, "Print one JSON object instead of the summary (keys in docs/cli.md)");
    cmd->add_option("-o,--output", args->output, "Write to FILE instead of standard output")
        ->check(non_empty_name("output file"));
    add_engine_options(*cmd, args->engine);
    cmd->callback([args, &result] { result.exit_code = run_extract(*args); });
}

}  // namespace easecam::host
