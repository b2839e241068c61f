// The evaluation's inputs as 8-bit mono Y4M files in a cache folder outside the repository,
// made on demand with Debian's ffmpeg (the commands of each data folder's SOURCE.md), so one
// reader (common/ Y4mFileSource) serves videos and image sequences alike.
#pragma once

#include <optional>
#include <string>

#include "easecam/common/expected.h"

namespace easecam::eval {

// Where the third-party data is: $EASECAM_DATA if set, else the first of
// <source>/../shared/data and <source>/../../shared/data that exists (the main checkout and a
// worktree under it), else the first.
std::string default_data_dir(const std::string& source_dir);

// The absolute path of `program` on $PATH, if any.
std::optional<std::string> find_program(const std::string& program);

struct CachedFrames {
    std::string path;         // the Y4M file
    int width = 0, height = 0, frames = 0;
    double fps = 0;
    bool downscaled = false;  // true: the source exceeded the engine capacity and was halved
};

// A video file: `ffmpeg -i IN -an -fps_mode passthrough -pix_fmt gray -f yuv4mpegpipe OUT`
// (SOURCE.md's "as asked" command: full-range luma), with a 2x area downscale inserted when the
// decoded frames (after the rotation tag is applied) exceed the engine capacity, or always with
// `force_half` (a faster subset for tests). Reused when the cached file already exists.
Expected<CachedFrames> cache_video(const std::string& input, const std::string& cache_dir, const std::string& name,
                                   bool force_half = false);

// `count` images named by the printf pattern (e.g. ".../frame%02d.png") from number `first`,
// decoded by ffmpeg without any value change (8-bit gray in, 8-bit gray out).
Expected<CachedFrames> cache_image_sequence(const std::string& pattern, int first, int count,
                                            const std::string& cache_dir, const std::string& name);

}  // namespace easecam::eval
