#include "eval/media_cache.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "easecam/algo/capacity.h"
#include "easecam/common/y4m.h"
#include "support/subprocess.h"

namespace easecam::eval {

namespace {

namespace fs = std::filesystem;

Expected<CachedFrames> describe(const std::string& path, bool downscaled) {
    auto reader = media::Y4mReader::open(path);
    if (!reader) return reader.error();
    auto count = reader->count_frames();
    if (!count) return count.error();
    CachedFrames c;
    c.path = path;
    c.width = reader->info().width;
    c.height = reader->info().height;
    c.fps = reader->info().fps();
    c.frames = static_cast<int>(*count);
    c.downscaled = downscaled;
    return c;
}

// Runs ffmpeg writing `output` through a temporary name, so an interrupted run leaves no file
// that looks complete.
Status run_ffmpeg(std::vector<std::string> args, const std::string& output) {
    const auto ffmpeg = find_program("ffmpeg");
    if (!ffmpeg) return make_error("ffmpeg not found on PATH (Debian package ffmpeg: scripts/install-deps.sh --with-eval)");
    std::error_code ec;
    fs::create_directories(fs::path(output).parent_path(), ec);
    const std::string tmp = output + ".part";
    std::vector<std::string> argv{*ffmpeg, "-nostdin", "-loglevel", "error", "-y"};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"-f", "yuv4mpegpipe", tmp});
    const test::ProcessResult r = test::run_process(argv, 600);
    if (r.exit_code != 0) {
        fs::remove(tmp, ec);
        return make_error("ffmpeg failed making " + output + ": " + r.err);
    }
    fs::rename(tmp, output, ec);
    if (ec) return make_error("cannot rename " + tmp + ": " + ec.message());
    return {};
}

}  // namespace

std::string default_data_dir(const std::string& source_dir) {
    if (const char* env = std::getenv("EASECAM_DATA"); env && *env) return env;
    for (const char* rel : {"/../shared/data", "/../../shared/data"}) {
        std::error_code ec;
        const fs::path p = fs::weakly_canonical(fs::path(source_dir + rel), ec);
        if (!ec && fs::is_directory(p)) return p.string();
    }
    return source_dir + "/../shared/data";
}

std::optional<std::string> find_program(const std::string& program) {
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/bin:/bin";
    std::size_t start = 0;
    while (start <= dirs.size()) {
        const std::size_t end = dirs.find(':', start);
        const std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
        const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
        if (access(candidate.c_str(), X_OK) == 0) return candidate;
        if (end == std::string::npos) break;
        start = end + 1;
    }
    return std::nullopt;
}

Expected<CachedFrames> cache_video(const std::string& input, const std::string& cache_dir, const std::string& name,
                                   bool force_half) {
    if (!fs::exists(input)) return make_error(input + ": not found");
    const std::string out = cache_dir + "/" + name + ".y4m";
    const std::string half_out = cache_dir + "/" + name + ".half.y4m";
    if (fs::exists(half_out)) return describe(half_out, true);
    if (!force_half && !fs::exists(out)) {
        if (Status s = run_ffmpeg({"-i", input, "-an", "-fps_mode", "passthrough", "-pix_fmt", "gray"}, out); !s)
            return s.error();
    }
    if (!force_half) {
        auto full = describe(out, false);
        if (!full || (full->width <= algo::kMaxWidth && full->height <= algo::kMaxHeight)) return full;
    }
    // Larger than the engine capacity: halve it (2x2 area average), keep the half-size file only.
    const std::string scale = "scale=trunc(iw/4)*2:trunc(ih/4)*2:flags=area";
    if (Status s = run_ffmpeg({"-i", input, "-an", "-fps_mode", "passthrough", "-vf", scale, "-pix_fmt", "gray"}, half_out);
        !s)
        return s.error();
    std::error_code ec;
    fs::remove(out, ec);
    return describe(half_out, true);
}

Expected<CachedFrames> cache_image_sequence(const std::string& pattern, int first, int count,
                                            const std::string& cache_dir, const std::string& name) {
    const std::string out = cache_dir + "/" + name + ".y4m";
    if (!fs::exists(out)) {
        if (Status s = run_ffmpeg({"-start_number", std::to_string(first), "-i", pattern, "-frames:v",
                                   std::to_string(count), "-pix_fmt", "gray"},
                                  out);
            !s)
            return s.error();
    }
    auto c = describe(out, false);
    if (c && c->frames != count)
        return make_error(out + ": holds " + std::to_string(c->frames) + " frames, expected " + std::to_string(count) +
                          " (delete it to remake)");
    return c;
}

}  // namespace easecam::eval
