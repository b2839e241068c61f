// easecam extract VIDEO: the offline analysis, the same algo/ code the appliance runs, on a Y4M
// (the built-in reader) or an MP4/MOV/MKV/WebM/AVI through FFmpeg (video_decoder.h).
#include <strings.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "commands.h"
#include "easecam/algo/analysis.h"
#include "easecam/common/analysis_json.h"
#include "easecam/common/band_workers.h"
#include "easecam/common/fd.h"
#include "easecam/common/y4m.h"
#include "engine_options.h"
#include "host_io.h"
#include "sparkline.h"
#include "video_decoder.h"

namespace easecam::host {

namespace {

struct ExtractArgs {
    std::string video;
    bool json = false;
    std::string output;
    std::string scale = "auto";  // "auto" or WxH
    std::optional<double> fps;
    EngineOptions engine;
};

// What the summary and the JSON say about the input besides the analysis.
struct InputFacts {
    StreamFacts stream;
    std::optional<VideoInfo> video;  // set when FFmpeg decoded it
    double fps() const { return stream.fps; }
};

void print_summary(std::FILE* out, const std::string& path, const InputFacts& info, const algo::TakeAnalysis& a) {
    std::fprintf(out, "%s: %dx%d, %.3f fps, %d frames (%.2f s)\n", path.c_str(), info.stream.width,
                 info.stream.height, info.fps(), a.frames, a.frames / info.fps());
    if (const auto& v = info.video)
        std::fprintf(out, "video: %s in %s, %dx%d as stored, %s rate%s\n", v->codec.c_str(), v->container.c_str(),
                     v->source_width, v->source_height, v->fps_from.c_str(),
                     v->variable_frame_rate ? " (the frame rate varies)" : "");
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

std::string summary_text(const std::string& path, const InputFacts& info, const algo::TakeAnalysis& a) {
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

// The JSON of `extract --json`; a video FFmpeg decoded adds a "video" object (a Y4M's output
// stays the appliance's analysis.json, key for key).
nlohmann::json extract_json(const algo::TakeAnalysis& a, const algo::EngineConfig& engine, const InputFacts& facts) {
    nlohmann::json j = analysis_to_json(a, engine, facts.stream);
    if (const auto& v = facts.video)
        j["video"] = {{"container", v->container},         {"codec", v->codec},
                      {"width", v->source_width},          {"height", v->source_height},
                      {"scaled", v->scaled()},             {"fps_from", v->fps_from},
                      {"variable_frame_rate", v->variable_frame_rate}, {"rotation", v->rotation_deg},
                      {"interlaced", v->interlaced}};
    return j;
}

// Runs the analysis on an opened source (a Y4mFileSource or a VideoFileSource) and writes it.
template <class Source>
int analyse_and_write(const ExtractArgs& args, Source& source, const InputFacts& facts) {
    auto config = make_analysis_config(args.engine, facts.stream.width, facts.stream.height);
    if (!config) {
        return report_error("extract", config.error().message, kExitUsage);
    }
    if (source.frame_count() < algo::kStackFrames) {
        return report_error("extract", fmt::format("'{}' has {} frames; at least {} are needed", args.video,
                                                   source.frame_count(), algo::kStackFrames),
                            kExitUsage);
    }
    if (config->segment_given && config->segment.te >= source.frame_count()) {
        return report_error("extract", fmt::format("--te {} is past the last frame ({})", config->segment.te,
                                                   source.frame_count() - 1),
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
    if (algo::Status s = algo::analyse_take(*engine, source, config.value(), *analysis); !s) {
        const std::string detail = source.last_error().empty() ? "" : " (" + source.last_error() + ")";
        report_error("extract", s.message() + detail);
        // A corrupt or truncated file is bad input like any other (2); an I/O error is not (1).
        const bool io = s.code() == algo::StatusCode::kSourceFailed && !source.last_error_is_bad_data();
        return io ? kExitFailure : kExitUsage;
    }
    const std::string text = args.json ? extract_json(*analysis, config->engine, facts).dump() + "\n"
                                       : summary_text(args.video, facts, *analysis);
    // -o goes through the host's one writer: a regular file replaced whole, a device or FIFO
    // written in place (never replaced by a file).
    if (Status st = write_output(args.output.empty() ? "-" : args.output, text); !st) {
        return report_error("extract", st.error().message);
    }
    return kExitOk;
}

// A Y4M by its signature or its .y4m name (whose errors then speak of Y4M); anything else goes
// to FFmpeg. Only a regular file is read at all: /dev/zero or a FIFO is refused at once, as
// for every other input.
Expected<bool> is_y4m_file(const std::string& path) {
    auto fd = open_regular_file(path);
    if (!fd) return fd.error();
    const std::string ext = std::filesystem::path(path).extension().string();
    if (ext.size() == 4 && ::strncasecmp(ext.c_str(), ".y4m", 4) == 0) return true;
    char head[9] = {};
    const ssize_t n = ::read(fd->get(), head, sizeof head);
    if (n < 0) return errno_error("cannot read", path);
    if (n == 0) return make_error("'" + path + "' is empty");
    return n == sizeof head && std::memcmp(head, "YUV4MPEG2", sizeof head) == 0;
}

Expected<VideoOpenOptions> video_options(const ExtractArgs& args) {
    VideoOpenOptions o;
    o.fps = args.fps;
    if (args.scale != "auto") {
        int wh[2];
        if (!parse_dims(args.scale, wh, 2))
            return make_error("--scale must be 'auto' or WxH in pixels, not '" + args.scale + "'");
        if (wh[0] < 16 || wh[1] < 12)
            return make_error("--scale " + args.scale + " is smaller than the engine's least frame, 16x12");
        if (wh[0] > o.max_width || wh[1] > o.max_height)
            return make_error("--scale " + args.scale + " is larger than this build's capacity of " +
                              std::to_string(o.max_width) + "x" + std::to_string(o.max_height) +
                              " (EASECAM_CAPACITY); leave --scale out to fit the frames into it automatically");
        o.scale_to = {wh[0], wh[1]};
    }
    return o;
}

int run_video(const ExtractArgs& args, VideoOpenOptions options) {
    auto source = VideoFileSource::open(args.video, options);
    if (!source) {
        return report_error("extract", source.error().message, kExitUsage);
    }
    const VideoInfo& v = source->info();
    for (const std::string& w : v.warnings) std::fprintf(stderr, "%swarning: %s\n", message_prefix("extract").c_str(), w.c_str());
    const InputFacts facts{{v.fps(), v.width, v.height}, v};
    return analyse_and_write(args, source.value(), facts);
}

int run_extract(const ExtractArgs& args) {
    if (args.fps && !(std::isfinite(*args.fps) && *args.fps > 0 && *args.fps <= 1000)) {
        return report_error("extract", fmt::format("--fps must be a rate above 0 and at most 1000, not {}", *args.fps),
                            kExitUsage);
    }
    // `-o` naming the video itself would replace the recording with its analysis.
    std::error_code ec;
    if (!args.output.empty() && args.output != "-" && std::filesystem::equivalent(args.output, args.video, ec)) {
        return report_error("extract", "-o '" + args.output + "' is the input video; refusing to write over it",
                            kExitUsage);
    }
    auto options = video_options(args);
    if (!options) {
        return report_error("extract", options.error().message, kExitUsage);
    }
    auto y4m = is_y4m_file(args.video);
    if (!y4m) {
        return report_error("extract", y4m.error().message, kExitUsage);
    }
    if (!*y4m) return run_video(args, *options);
    auto source = media::Y4mFileSource::open(args.video);
    if (!source) {
        return report_error("extract", source.error().message, kExitUsage);
    }
    const media::Y4mInfo info = source->info();
    // A Y4M to scale (--scale, or larger than the capacity) goes through FFmpeg's Y4M demuxer,
    // which has the scaler; one that fits stays on the built-in reader, bit for bit the appliance's.
    if (options->scale_to || info.width > options->max_width || info.height > options->max_height) {
        options->formats += ",yuv4mpegpipe";
        return run_video(args, *options);
    }
    const InputFacts facts{{args.fps.value_or(info.fps()), info.width, info.height}, std::nullopt};
    return analyse_and_write(args, source.value(), facts);
}

}  // namespace

void register_extract(CLI::App& app, CommandResult& result) {
    auto args = std::make_shared<ExtractArgs>();
    CLI::App* cmd = app.add_subcommand(
        "extract", "Analyse a gesture video (Y4M, MP4, MOV, MKV) offline: speed, marker, segment, timing curve");
    cmd->add_option("video", args->video,
                    "YUV4MPEG2 file (8-bit mono, or the luma of 4:2:0/4:2:2/4:4:4), or MP4/MOV/MKV/WebM/AVI "
                    "(decoded by FFmpeg)")
        ->required();
    cmd->add_flag("--json", args->json, "Print one JSON object instead of the summary (keys in docs/cli.md)");
    cmd->add_option("-o,--output", args->output, "Write to FILE instead of standard output")
        ->check(non_empty_name("output file"));
    cmd->add_option("--scale", args->scale,
                    "Analyse the frames at WxH pixels; 'auto' (default) fits frames larger than this build's "
                    "capacity into it, keeping the aspect")
        ->capture_default_str();
    cmd->add_option("--fps", args->fps, "Frame rate of the recording, instead of the one the file states");
    add_engine_options(*cmd, args->engine);
    cmd->callback([args, &result] { result.exit_code = run_extract(*args); });
}

}  // namespace easecam::host
