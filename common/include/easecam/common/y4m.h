// YUV4MPEG2 (Y4M) files: the one reader used by `easecam extract`, the take store and the
// recorded-frame camera, and the writer used by the take store and the synthetic tools.
//
// Accepted: 8-bit `C` tags mono, 420 (420jpeg, 420paldv, 420mpeg2, 420), 422, 444, 444alpha;
// no C tag means 420jpeg. Only the luma plane is read; chroma is skipped. Interlaced, 10-bit
// and other layouts are refused with a message naming the tag.
#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "easecam/algo/analysis.h"
#include "easecam/common/expected.h"

namespace easecam::media {

enum class Chroma { kMono, k420, k422, k444, k444Alpha };

struct Y4mInfo {
    int width = 0;
    int height = 0;
    int fps_num = 30;
    int fps_den = 1;
    Chroma chroma = Chroma::k420;
    std::string chroma_tag = "420jpeg";  // as written in the header
    double fps() const { return fps_den > 0 ? double(fps_num) / fps_den : 0.0; }
    std::size_t luma_bytes() const { return std::size_t(width) * height; }
    std::size_t chroma_bytes() const;  // bytes of chroma (and alpha) after the luma per frame
};

struct FileCloser {
    void operator()(std::FILE* f) const {
        if (f) std::fclose(f);
    }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

class Y4mReader {
public:
    static Expected<Y4mReader> open(const std::string& path);

    const Y4mInfo& info() const { return info_; }
    const std::string& path() const { return path_; }
    // Reads the next frame's luma (width x height bytes, stride = width) into `luma`.
    // Returns false at the clean end of the file; an error for a truncated or corrupt frame,
    // naming the file and the frame number (0-based). After an error the position is unknown
    // (next_frame() is -1) until seek().
    Expected<bool> read_frame(std::span<uint8_t> luma);
    // Random access: positions the reader before frame `index`. Needs frames of fixed size
    // (true unless a FRAME line carries parameters; then seek reads forward).
    Status seek(int64_t index);
    // Frames in the file, counted from its size (regular files) or by reading through.
    Expected<int64_t> count_frames();
    int64_t next_frame() const { return next_; }

    // Whether the last failed read or seek failed on the system (an I/O error) rather than on
    // the file's content (a corrupt FRAME line, a truncated frame): bad input is the user's.
    bool last_failure_was_io() const { return io_failed_; }

private:
    Y4mReader() = default;
    Error io_failure(const std::string& what);
    Status read_frame_header();
    Expected<bool> read_frame_here(std::span<uint8_t> luma);
    std::string path_;
    FilePtr file_;
    Y4mInfo info_;
    long data_start_ = 0;  // offset of the first FRAME line
    int64_t next_ = 0;
    bool io_failed_ = false;
};

class Y4mWriter {
public:
    // Creates `path` and writes the stream header. Mono files carry luma only; 420 files get
    // neutral (128) chroma so that every player shows them.
    static Expected<Y4mWriter> create(const std::string& path, const Y4mInfo& info);
    Status write_frame(std::span<const uint8_t> luma);
    // Flushes; with `sync`, also fsyncs the file so it survives a power cut.
    Status close(bool sync = false);
    const Y4mInfo& info() const { return info_; }

private:
    Y4mWriter() = default;
    std::string path_;
    FilePtr file_;
    Y4mInfo info_;
    std::vector<uint8_t> chroma_;
};

// A take's frames held in memory, as algo::FrameSource for analyse_take().
class MemoryFrameSource final : public algo::FrameSource {
public:
    MemoryFrameSource(int width, int height) : width_(width), height_(height) {}
    void add(std::vector<uint8_t> luma) { frames_.push_back(std::move(luma)); }
    int frame_count() const override { return static_cast<int>(frames_.size()); }
    algo::Status frame(int index, algo::GrayFrame& out) override;
    int width() const { return width_; }
    int height() const { return height_; }

private:
    int width_;
    int height_;
    std::vector<std::vector<uint8_t>> frames_;
};

// A Y4M file as algo::FrameSource: reads frames on demand (sequential reads cost no seek), so
// a long take never has to fit in memory.
class Y4mFileSource final : public algo::FrameSource {
public:
    static Expected<Y4mFileSource> open(const std::string& path);
    int frame_count() const override { return static_cast<int>(count_); }
    algo::Status frame(int index, algo::GrayFrame& out) override;
    const Y4mInfo& info() const { return reader_.info(); }
    // The message of the last failed frame() call (algo::Status carries static text only).
    const std::string& last_error() const { return last_error_; }
    // Whether that failure is the file's content (corrupt or truncated), not an I/O error.
    bool last_error_is_bad_data() const { return bad_data_; }

private:
    explicit Y4mFileSource(Y4mReader reader) : reader_(std::move(reader)) {}
    Y4mReader reader_;
    int64_t count_ = 0;
    std::vector<uint8_t> luma_;
    std::string last_error_;
    bool bad_data_ = false;
};

}  // namespace easecam::media
