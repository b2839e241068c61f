// `easecam extract` on the videos people have (docs/cli.md): a rendered take encoded by Debian's
// ffmpeg into MP4 (H.264), MOV (MPEG-4 part 2) and MKV (FFV1, lossless), each extracted and
// compared with the Y4M it came from; the warnings for scaled, rotated and variable-rate
// video; and bad input (truncated, corrupt, not a video, /dev/zero, a FIFO). Skips loudly
// without the ffmpeg program.
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "protocol/process.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using easecam::test::RunResult;
using easecam::test::ScratchDir;
using easecam::test::run_command;
using easecam::test::slurp;
using easecam::test::spit;
using nlohmann::json;

namespace {

bool have_ffmpeg() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

// ffmpeg ARGS... (quiet, one thread, never asking); true when it exited 0.
bool ffmpeg(const ScratchDir& dir, std::vector<std::string> args) {
    std::vector<std::string> argv{"/bin/sh", "-c", "exec ffmpeg -nostdin -hide_banner -loglevel error -y \"$@\"",
                                  "ffmpeg"};
    argv.insert(argv.end(), args.begin(), args.end());
    const RunResult r = run_command(argv, dir.path(), 120000);
    if (r.status != 0) std::printf("\nffmpeg %s failed (%d): %s\n", args.back().c_str(), r.status, r.err.c_str());
    return r.status == 0;
}

RunResult extract(const ScratchDir& dir, std::vector<std::string> args, int timeout_ms = 120000) {
    args.insert(args.begin(), {EASECAM_BINARY, "extract"});
    return run_command(args, dir.path(), timeout_ms);
}

json extract_json(const ScratchDir& dir, const std::string& video, std::vector<std::string> more = {}) {
    std::vector<std::string> args{video, "--json"};
    args.insert(args.end(), more.begin(), more.end());
    const RunResult r = extract(dir, args);
    CHECK_EQUAL_TEXT(0, r.status, (video + ": " + r.err).c_str());
    json j = json::parse(r.out, nullptr, false);
    CHECK_FALSE_TEXT(j.is_discarded(), r.out.c_str());
    return j;
}

// Pearson's r of two speed lists over the frames where both are defined, with each scaled by k.
double speed_correlation(const json& a, const json& b) {
    double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
    int n = 0;
    for (std::size_t t = 0; t < a["speed"].size() && t < b["speed"].size(); ++t) {
        if (a["speed"][t].is_null() || b["speed"][t].is_null()) continue;
        const double x = a["speed"][t].get<double>(), y = b["speed"][t].get<double>();
        sa += x, sb += y, saa += x * x, sbb += y * y, sab += x * y, ++n;
    }
    const double cov = sab - sa * sb / n, va = saa - sa * sa / n, vb = sbb - sb * sb / n;
    return cov / std::sqrt(va * vb);
}

double peak_speed(const json& a) {
    double peak = 0;
    for (const json& v : a["speed"])
        if (v.is_number()) peak = std::max(peak, v.get<double>());
    return peak;
}

// The share of the move made by frame f (0 before the segment, 1 after it).
double made_by(const json& a, int f) {
    const int ts = a["segment"]["ts"].get<int>();
    double made = 0;
    for (int i = 0; i < static_cast<int>(a["timing"].size()) && ts + i + 1 <= f; ++i) made += a["timing"][i].get<double>();
    return made;
}

// The largest difference between the two timing curves' share of the move made, frame by frame
// (so a segment that starts a frame later is compared where its frames are).
double timing_gap(const json& a, const json& b) {
    double gap = 0;
    for (int f = 0; f < a["frames"].get<int>(); ++f) gap = std::max(gap, std::fabs(made_by(a, f) - made_by(b, f)));
    return gap;
}

}  // namespace

TEST_GROUP(ExtractVideo) {
    std::unique_ptr<ScratchDir> dir;
    std::string y4m;
    bool ready = false;
    void setup() override {
        dir = std::make_unique<ScratchDir>("easecam-video");
        if (!have_ffmpeg()) {
            std::printf("\nSKIPPED: ffmpeg is not installed (scripts/install-deps.sh installs it); no clip to encode\n");
            return;
        }
        y4m = *dir / "g.y4m";
        const std::string synth = std::string(EASECAM_SYNTH_TOOL) + " -o " + y4m +
                                  " --ease inout --dx 60 --frames 15,40,15 --noise 2 >/dev/null 2>&1";
        CHECK_EQUAL(0, std::system(synth.c_str()));
        ready = true;
    }
    void teardown() override { dir.reset(); }
};

// The requirement: a clip that ffmpeg encoded, in each container, gives the Y4M's
// analysis: lossless FFV1 in MKV bit for bit; H.264 in MP4 and MPEG-4 part 2 in MOV within
// the loss of the codec (speed r >= 0.99, segment within 2 frames, timing within 0.03).
TEST(ExtractVideo, ClipsFfmpegEncodedGiveTheY4msAnalysis) {
    if (!ready) return;
    const json ref = extract_json(*dir, y4m);
    CHECK_TRUE(ref["segment"].is_object());
    CHECK_FALSE(ref.contains("video"));  // a Y4M's JSON stays the appliance's analysis.json
    struct Clip {
        const char* name;
        std::vector<std::string> codec;
        const char* container;
        const char* codec_name;
    };
    const Clip clips[] = {
        {"g.mkv", {"-c:v", "ffv1", "-pix_fmt", "gray"}, "matroska,webm", "ffv1"},
        {"g.mp4", {"-c:v", "libx264", "-preset", "fast", "-crf", "16", "-pix_fmt", "yuv420p"}, "mov,mp4,m4a,3gp,3g2,mj2", "h264"},
        {"g.mov", {"-c:v", "mpeg4", "-q:v", "2", "-pix_fmt", "yuv420p"}, "mov,mp4,m4a,3gp,3g2,mj2", "mpeg4"},
    };
    for (const Clip& c : clips) {
        const std::string video = *dir / c.name;
        std::vector<std::string> args{"-i", y4m, "-threads", "1"};
        args.insert(args.end(), c.codec.begin(), c.codec.end());
        args.push_back(video);
        CHECK_TRUE_TEXT(ffmpeg(*dir, args), c.name);
        const json got = extract_json(*dir, video);
        CHECK_EQUAL_TEXT(ref["frames"].get<int>(), got["frames"].get<int>(), c.name);
        CHECK_EQUAL_TEXT(30.0, got["fps"].get<double>(), c.name);
        CHECK_EQUAL_TEXT(160, got["width"].get<int>(), c.name);
        STRCMP_EQUAL(c.container, got["video"]["container"].get<std::string>().c_str());
        STRCMP_EQUAL(c.codec_name, got["video"]["codec"].get<std::string>().c_str());
        STRCMP_EQUAL("average", got["video"]["fps_from"].get<std::string>().c_str());
        CHECK_FALSE_TEXT(got["video"]["variable_frame_rate"].get<bool>(), c.name);
        CHECK_FALSE_TEXT(got["video"]["scaled"].get<bool>(), c.name);
        if (std::string(c.codec_name) == "ffv1") {
            CHECK_TEXT(got["speed"] == ref["speed"], c.name);
            CHECK_TEXT(got["timing"] == ref["timing"], c.name);
            CHECK_TEXT(got["segment"] == ref["segment"], c.name);
            continue;
        }
        const double r = speed_correlation(ref, got);
        const double gap = timing_gap(ref, got);
        std::printf("\n  %s: speed r = %.4f, segment %s vs %s, cumulative timing within %.4f\n", c.name, r,
                    got["segment"].dump().c_str(), ref["segment"].dump().c_str(), gap);
        CHECK_TEXT(r >= 0.99, c.name);
        CHECK_TRUE_TEXT(got["segment"].is_object(), c.name);
        CHECK_TEXT(std::abs(got["segment"]["ts"].get<int>() - ref["segment"]["ts"].get<int>()) <= 2, c.name);
        CHECK_TEXT(std::abs(got["segment"]["te"].get<int>() - ref["segment"]["te"].get<int>()) <= 2, c.name);
        CHECK_TEXT(gap <= 0.03, c.name);
    }
}

// A phone's 1080p is past the capacity (640x480 by default): fitted into it automatically,
// keeping the aspect, with a warning saying so; --scale chooses the size; --fps the rate.
TEST(ExtractVideo, LargeFramesAreFittedAndTheRateCanBeGiven) {
    if (!ready) return;
    const json ref = extract_json(*dir, y4m);
    const std::string big = *dir / "big.mp4";
    CHECK_TRUE(ffmpeg(*dir, {"-i", y4m, "-threads", "1", "-vf", "scale=1280:960:flags=bicubic", "-c:v", "libx264",
                             "-preset", "fast", "-crf", "16", "-pix_fmt", "yuv420p", big}));
    const RunResult r = extract(*dir, {big, "--json"});
    CHECK_EQUAL_TEXT(0, r.status, r.err.c_str());
    STRCMP_CONTAINS("easecam extract: warning: frames of 1280x960 are analysed at 640x480 (this build's capacity is "
                    "640x480; --scale WxH chooses another size)",
                    r.err.c_str());
    const json got = json::parse(r.out);
    CHECK_EQUAL(640, got["width"].get<int>());
    CHECK_EQUAL(480, got["height"].get<int>());
    CHECK_EQUAL(1280, got["video"]["width"].get<int>());
    CHECK_TRUE(got["video"]["scaled"].get<bool>());
    // Four times the pixels a frame: four times the speed, the same shape.
    const double ratio = peak_speed(got) / peak_speed(ref);
    std::printf("\n  1280x960 fitted to 640x480: speed r = %.4f, peak ratio %.3f\n", speed_correlation(ref, got), ratio);
    CHECK(speed_correlation(ref, got) >= 0.99);
    CHECK(ratio > 3.6 && ratio < 4.4);

    const json scaled = extract_json(*dir, big, {"--scale", "160x120", "--fps", "24"});
    CHECK_EQUAL(160, scaled["width"].get<int>());
    CHECK_EQUAL(24.0, scaled["fps"].get<double>());
    STRCMP_EQUAL("given", scaled["video"]["fps_from"].get<std::string>().c_str());
    CHECK(speed_correlation(ref, scaled) >= 0.99);
    // A Y4M to scale takes the same road (FFmpeg's Y4M demuxer and the scaler).
    const json half = extract_json(*dir, y4m, {"--scale", "80x60"});
    CHECK_EQUAL(80, half["width"].get<int>());
    STRCMP_EQUAL("yuv4mpegpipe", half["video"]["container"].get<std::string>().c_str());

    const RunResult too_big = extract(*dir, {big, "--scale", "1280x960"});
    CHECK_EQUAL_TEXT(2, too_big.status, too_big.err.c_str());
    STRCMP_CONTAINS("--scale 1280x960 is larger than this build's capacity of 640x480", too_big.err.c_str());
    const RunResult tiny = extract(*dir, {big, "--scale", "8x8"});
    CHECK_EQUAL_TEXT(2, tiny.status, tiny.err.c_str());
    STRCMP_CONTAINS("--scale 8x8 is smaller than the engine's least frame, 16x12", tiny.err.c_str());
    CHECK_TEXT(tiny.err.find("warning") == std::string::npos, tiny.err.c_str());
    const RunResult bad_rate = extract(*dir, {big, "--fps", "0"});
    CHECK_EQUAL_TEXT(2, bad_rate.status, bad_rate.err.c_str());
    STRCMP_CONTAINS("--fps must be a rate above 0", bad_rate.err.c_str());
}

// Phones: a rotation in the file's display matrix, and frame intervals that vary; and
// interlaced video from a camcorder.
TEST(ExtractVideo, RotationAndAVaryingRateAreSaid) {
    if (!ready) return;
    const std::string rotated = *dir / "rotated.mp4", vfr = *dir / "vfr.mkv";
    CHECK_TRUE(ffmpeg(*dir, {"-i", y4m, "-threads", "1", "-c:v", "libx264", "-preset", "fast", "-pix_fmt", "yuv420p",
                             rotated}));
    // A phone held upright: the track header's matrix turns the picture 90 degrees clockwise
    // (Debian's ffmpeg 5.1 has no option that writes it). The matrix is 44 bytes past "tkhd".
    std::string bytes = slurp(rotated);
    const std::size_t tkhd = bytes.find("tkhd");
    CHECK(tkhd != std::string::npos);
    const uint32_t matrix[9] = {0, 0x10000, 0, 0xFFFF0000u, 0, 0, 0, 0, 0x40000000};
    for (int k = 0; k < 9; ++k)
        for (int b = 0; b < 4; ++b) bytes[tkhd + 44 + 4 * k + b] = char(matrix[k] >> (24 - 8 * b));
    spit(rotated, bytes);
    const RunResult r = extract(*dir, {rotated, "--json"});
    CHECK_EQUAL_TEXT(0, r.status, r.err.c_str());
    STRCMP_CONTAINS("warning: the video asks to be shown rotated by 90 degrees clockwise", r.err.c_str());
    CHECK_EQUAL(90.0, json::parse(r.out)["video"]["rotation"].get<double>());
    // Every third interval 50 ms instead of 33: the average rate, and a warning with figures.
    CHECK_TRUE(ffmpeg(*dir, {"-i", y4m, "-threads", "1", "-vf", "setpts='(N+floor(N/3)/2)/30/TB'", "-fps_mode",
                             "passthrough", "-c:v", "ffv1", "-pix_fmt", "gray", vfr}));
    const RunResult v = extract(*dir, {vfr, "--json"});
    CHECK_EQUAL_TEXT(0, v.status, v.err.c_str());
    STRCMP_CONTAINS("warning: the video's frame rate varies (frame intervals", v.err.c_str());
    STRCMP_CONTAINS("the average of its timestamps", v.err.c_str());
    const json got = json::parse(v.out);
    CHECK_TRUE(got["video"]["variable_frame_rate"].get<bool>());
    STRCMP_EQUAL("timestamps", got["video"]["fps_from"].get<std::string>().c_str());
    // Interlaced H.264 (top field first): analysed, with a word on deinterlacing.
    const std::string interlaced = *dir / "interlaced.mp4";
    CHECK_TRUE(ffmpeg(*dir, {"-i", y4m, "-threads", "1", "-c:v", "libx264", "-preset", "fast", "-pix_fmt", "yuv420p",
                             "-flags", "+ildct+ilme", "-x264opts", "tff=1", interlaced}));
    const RunResult il = extract(*dir, {interlaced, "--json"});
    CHECK_EQUAL_TEXT(0, il.status, il.err.c_str());
    STRCMP_CONTAINS("warning: the video is interlaced", il.err.c_str());
    CHECK_TRUE(json::parse(il.out)["video"]["interlaced"].get<bool>());
    CHECK(got["fps"].get<double>() > 25 && got["fps"].get<double>() < 27);  // 70 frames over 2.67 s
}

// Bad input: each refused with exit 2 and a message saying what is wrong, at once (no hang on
// a FIFO, no endless read of /dev/zero), and the input left as it was.
TEST(ExtractVideo, BadVideosAreRefusedWithTheReason) {
    if (!ready) return;
    const std::string mp4 = *dir / "g.mp4", fast = *dir / "fast.mp4";
    CHECK_TRUE(ffmpeg(*dir, {"-i", y4m, "-threads", "1", "-c:v", "libx264", "-preset", "fast", "-pix_fmt", "yuv420p", mp4}));
    CHECK_TRUE(ffmpeg(*dir, {"-i", y4m, "-threads", "1", "-c:v", "mpeg4", "-q:v", "2", "-movflags", "+faststart", fast}));
    const std::string bytes = slurp(mp4), fast_bytes = slurp(fast);
    // The index (moov) is written last by default: a copy cut short has none.
    spit(*dir / "cut.mp4", bytes.substr(0, bytes.size() / 2));
    // With the index first, the frames run out part way.
    spit(*dir / "cut-fast.mp4", fast_bytes.substr(0, fast_bytes.size() * 6 / 10));
    spit(*dir / "notes.mp4", "these are my notes, not a video\n");
    // An audio file has no video stream.
    CHECK_TRUE(ffmpeg(*dir, {"-f", "lavfi", "-i", "sine=frequency=440:duration=1", "-c:a", "flac", *dir / "tone.mkv"}));
    // The middle third of the frames' data overwritten: a corrupt frame, named.
    std::string broken = fast_bytes;
    for (std::size_t i = broken.size() / 2; i < broken.size() / 2 + broken.size() / 6; ++i) broken[i] = char(i * 7);
    spit(*dir / "corrupt.mp4", broken);
    CHECK_EQUAL(0, ::symlink("/dev/zero", (*dir / "zero.mp4").c_str()));
    CHECK_EQUAL(0, ::mkfifo((*dir / "fifo.mkv").c_str(), 0600));
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"cut.mp4", "moov atom not found"},
        {"cut-fast.mp4", "is truncated"},
        {"notes.mp4", "is not a video extract can read (MP4, MOV, MKV, WebM, AVI or Y4M), or is damaged"},
        {"tone.mkv", "has no video stream"},
        {"corrupt.mp4", "is corrupt"},
        {"zero.mp4", "is a character device, not a regular file"},
        {"fifo.mkv", "is a FIFO, not a regular file"},
        {"missing.mp4", "No such file or directory"},
    };
    for (const auto& [name, expect] : cases) {
        const std::string path = *dir / name;
        const auto start = std::chrono::steady_clock::now();
        const RunResult r = extract(*dir, {path, "--json"}, 30000);
        const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::printf("\n  %s: exit %d in %.2f s: %s", name.c_str(), r.status, s, r.err.c_str());
        CHECK_EQUAL_TEXT(2, r.status, (name + ": " + r.err).c_str());
        STRCMP_CONTAINS("easecam extract: ", r.err.c_str());
        STRCMP_CONTAINS(("'" + path + "'").c_str(), r.err.c_str());
        STRCMP_CONTAINS(expect.c_str(), r.err.c_str());
        CHECK_TEXT(r.out.empty(), name.c_str());
        CHECK_TEXT(s < 20, name.c_str());
    }
    CHECK_TRUE(slurp(*dir / "notes.mp4") == "these are my notes, not a video\n");
    // `-o` naming the input would have replaced the recording with its JSON.
    const RunResult over = extract(*dir, {mp4, "--json", "-o", mp4});
    CHECK_EQUAL_TEXT(2, over.status, over.err.c_str());
    STRCMP_CONTAINS("is the input video; refusing to write over it", over.err.c_str());
    CHECK_TRUE(slurp(mp4) == bytes);
}
