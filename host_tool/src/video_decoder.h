// Video files through Debian's FFmpeg libraries (libavformat, libavcodec, libswscale) as the
// engine's 8-bit luma frames: what `easecam extract` reads besides its built-in Y4M (MP4/MOV
// from a phone, MKV/WebM or AVI from a webcam). docs/cli.md, "Input videos".
//
// The FFmpeg C objects live in RAII holders below; every failure comes back as an Error whose
// message names the file, the frame where it applies and FFmpeg's own words (av_strerror, and
// the library's last logged complaint, e.g. "moov atom not found").
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "easecam/algo/analysis.h"
#include "easecam/common/expected.h"

struct AVFormatContext;
struct AVCodecContext;
struct AVFrame;
struct AVPacket;
struct SwsContext;

namespace easecam::host {

struct FormatContextCloser { void operator()(AVFormatContext* c) const; };
struct CodecContextFreer { void operator()(AVCodecContext* c) const; };
struct FrameFreer { void operator()(AVFrame* f) const; };
struct PacketFreer { void operator()(AVPacket* p) const; };
struct SwsContextFreer { void operator()(SwsContext* s) const; };
using FormatContextPtr = std::unique_ptr<AVFormatContext, FormatContextCloser>;
using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextFreer>;
using FramePtr = std::unique_ptr<AVFrame, FrameFreer>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFreer>;
using SwsContextPtr = std::unique_ptr<SwsContext, SwsContextFreer>;

// How the decoded pictures become the engine's frames.
struct VideoOpenOptions {
    int max_width = algo::kMaxWidth;    // the engine's capacity: larger pictures are scaled down
    int max_height = algo::kMaxHeight;  // to fit, keeping the aspect (scale_to unset)
    std::optional<std::pair<int, int>> scale_to;  // exact output size (--scale WxH)
    std::optional<double> fps;          // --fps: overrides the stream's rate
    int max_frames = algo::kMaxTakeFrames;
    // The demuxers accepted; "yuv4mpegpipe" is added where a Y4M needs scaling (cmd_extract).
    std::string formats = "mov,mp4,m4a,3gp,3g2,mj2,matroska,webm,avi";
};

// What the first pass over the file found.
struct VideoInfo {
    std::string container;    // FFmpeg's demuxer name, e.g. "mov,mp4,m4a,3gp,3g2,mj2"
    std::string codec;        // e.g. "h264"
    int source_width = 0;     // the pictures as stored
    int source_height = 0;
    int width = 0;            // as analysed (after any scaling)
    int height = 0;
    int fps_num = 0;
    int fps_den = 1;
    // "given" (--fps), "average" (avg_frame_rate), "real" (r_frame_rate, where no average is
    // stated) or "timestamps" (the average of a variable-rate stream's frame times)
    std::string fps_from;
    bool variable_frame_rate = false;
    double rotation_deg = 0;  // display rotation the file asks for (phones), degrees clockwise
    bool interlaced = false;
    int64_t frames = 0;
    std::vector<std::string> warnings;  // for stderr, one sentence each
    double fps() const { return fps_den > 0 ? double(fps_num) / fps_den : 0.0; }
    bool scaled() const { return width != source_width || height != source_height; }
};

// One pass of decoding: the pictures of the file's main video stream in order.
class VideoDecoder {
public:
    static Expected<VideoDecoder> open(const std::string& path, const VideoOpenOptions& options);
    VideoDecoder(VideoDecoder&&) noexcept;
    VideoDecoder& operator=(VideoDecoder&&) noexcept;
    ~VideoDecoder();

    // Size, codec and rate as the container states them (frames, variable rate: see probe()).
    const VideoInfo& info() const { return info_; }
    // Decodes the next picture into `luma` (info().width x info().height, stride = width).
    // False at the clean end; an error naming the frame (0-based) for a corrupt or truncated one.
    Expected<bool> read_frame(std::span<uint8_t> luma);
    int64_t next_frame() const { return next_; }
    // Presentation time of the last picture read, in seconds (NaN when the file has none).
    double last_time_s() const { return last_time_s_; }
    // Whether the last error is the file's content (exit 2) rather than the system's (exit 1).
    bool last_error_is_bad_data() const { return bad_data_; }

private:
    VideoDecoder();
    Error fail(const std::string& what, int averror);
    Expected<bool> receive(std::span<uint8_t> luma);
    Status convert(std::span<uint8_t> luma);
    std::string path_;
    FormatContextPtr format_;
    CodecContextPtr codec_;
    FramePtr frame_;
    PacketPtr packet_;
    SwsContextPtr sws_;
    int stream_ = -1;
    double time_base_s_ = 0;
    bool draining_ = false;
    int64_t next_ = 0;
    double last_time_s_ = 0;
    bool bad_data_ = true;
    VideoInfo info_;
};

// A video file as algo::FrameSource, like media::Y4mFileSource: open() decodes it once through
// to count and check every frame and learn its timing; frame() decodes on demand (forwards, or
// from the start again when the analysis's second pass goes back), holding one frame at a time.
class VideoFileSource final : public algo::FrameSource {
public:
    static Expected<VideoFileSource> open(const std::string& path, const VideoOpenOptions& options);
    int frame_count() const override { return static_cast<int>(info_.frames); }
    algo::Status frame(int index, algo::GrayFrame& out) override;
    const VideoInfo& info() const { return info_; }
    const std::string& last_error() const { return last_error_; }
    bool last_error_is_bad_data() const { return bad_data_; }

private:
    VideoFileSource(std::string path, VideoOpenOptions options, VideoDecoder decoder, VideoInfo info);
    std::string path_;
    VideoOpenOptions options_;
    VideoDecoder decoder_;
    VideoInfo info_;
    std::vector<uint8_t> luma_;
    std::string last_error_;
    bool bad_data_ = false;
};

}  // namespace easecam::host
