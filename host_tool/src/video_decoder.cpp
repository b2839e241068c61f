#include "video_decoder.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/display.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>

namespace easecam::host {

void FormatContextCloser::operator()(AVFormatContext* c) const { avformat_close_input(&c); }
void CodecContextFreer::operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
void FrameFreer::operator()(AVFrame* f) const { av_frame_free(&f); }
void PacketFreer::operator()(AVPacket* p) const { av_packet_free(&p); }
void SwsContextFreer::operator()(SwsContext* s) const { sws_freeContext(s); }

namespace {

// FFmpeg's own complaint ("moov atom not found") says more than av_strerror's "Invalid data
// found when processing input"; its log is kept off the terminal and its last error line kept
// for the next message instead.
std::mutex g_log_mutex;
std::string g_last_log;

void keep_last_error_line(void*, int level, const char* fmt, va_list args) {
    if (level > AV_LOG_ERROR) return;
    char line[512];
    std::vsnprintf(line, sizeof line, fmt, args);
    std::string text(line);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    const std::lock_guard lock(g_log_mutex);
    g_last_log = text;
}

void quiet_ffmpeg_log() {
    static std::once_flag once;
    std::call_once(once, [] { av_log_set_callback(keep_last_error_line); });
}

std::string take_last_log() {
    const std::lock_guard lock(g_log_mutex);
    return std::exchange(g_last_log, std::string());
}

std::string av_error_text(int averror) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(averror, buf, sizeof buf);
    return buf;
}

// "(<av_strerror>; FFmpeg: <last log line>)": both where they differ.
std::string ffmpeg_words(int averror) {
    std::string words = av_error_text(averror);
    const std::string log = take_last_log();
    if (!log.empty() && log != words) words += "; FFmpeg: " + log;
    return "(" + words + ")";
}

// Errors on the file's side (exit 2) as opposed to the system's (exit 1).
bool is_bad_data(int averror) {
    return averror == AVERROR_INVALIDDATA || averror == AVERROR_EOF || averror == AVERROR_PATCHWELCOME ||
           averror == AVERROR_DECODER_NOT_FOUND || averror == AVERROR_DEMUXER_NOT_FOUND ||
           averror == AVERROR_STREAM_NOT_FOUND || averror == AVERROR_BUG || averror == AVERROR(EINVAL) ||
           averror == AVERROR(ENOSYS);
}

bool valid_rate(AVRational r) { return r.num > 0 && r.den > 0; }

// The largest size inside max_w x max_h with the aspect of w x h (w x h itself when it fits).
void fit_inside(int w, int h, int max_w, int max_h, int& out_w, int& out_h) {
    out_w = w;
    out_h = h;
    if (w <= max_w && h <= max_h) return;
    if (int64_t(w) * max_h >= int64_t(h) * max_w) {  // width is the tighter limit
        out_w = max_w;
        out_h = static_cast<int>(std::max<int64_t>(1, int64_t(h) * max_w / w));
    } else {
        out_h = max_h;
        out_w = static_cast<int>(std::max<int64_t>(1, int64_t(w) * max_h / h));
    }
}

// Pixel formats whose first plane is the 8-bit luma, one byte a pixel (yuv420p, yuvj420p,
// nv12, yuv422p, gray, ...): read as it is, as the Y4M path reads its luma, with no range change.
bool luma_plane_is_gray8(AVPixelFormat f) {
    const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(f);
    if (!d || (d->flags & (AV_PIX_FMT_FLAG_RGB | AV_PIX_FMT_FLAG_PAL | AV_PIX_FMT_FLAG_BE | AV_PIX_FMT_FLAG_BITSTREAM |
                           AV_PIX_FMT_FLAG_HWACCEL | AV_PIX_FMT_FLAG_FLOAT)))
        return false;
    const AVComponentDescriptor& y = d->comp[0];
    return d->nb_components >= 1 && y.plane == 0 && y.depth == 8 && y.step == 1 && y.shift == 0 && y.offset == 0;
}

}  // namespace

VideoDecoder::VideoDecoder() = default;
VideoDecoder::VideoDecoder(VideoDecoder&&) noexcept = default;
VideoDecoder& VideoDecoder::operator=(VideoDecoder&&) noexcept = default;
VideoDecoder::~VideoDecoder() = default;

Error VideoDecoder::fail(const std::string& what, int averror) {
    bad_data_ = is_bad_data(averror);
    return make_error("'" + path_ + "': " + what + " " + ffmpeg_words(averror));
}

Expected<VideoDecoder> VideoDecoder::open(const std::string& path, const VideoOpenOptions& options) {
    quiet_ffmpeg_log();
    take_last_log();
    VideoDecoder d;
    d.path_ = path;
    // "file:" keeps a name like "http://x" or "concat:a|b" a local file's name; the whitelists
    // keep a crafted playlist from opening other protocols or demuxers.
    AVDictionary* opts = nullptr;
    av_dict_set(&opts, "protocol_whitelist", "file", 0);
    av_dict_set(&opts, "format_whitelist", options.formats.c_str(), 0);
    AVFormatContext* raw = nullptr;
    const std::string url = "file:" + path;
    int rc = avformat_open_input(&raw, url.c_str(), nullptr, &opts);
    av_dict_free(&opts);
    if (rc < 0)
        return d.fail("is not a video extract can read (MP4, MOV, MKV, WebM, AVI or Y4M), or is damaged", rc);
    d.format_.reset(raw);
    if ((rc = avformat_find_stream_info(raw, nullptr)) < 0) return d.fail("cannot read the video's streams", rc);
    const AVCodec* decoder = nullptr;
    rc = av_find_best_stream(raw, AVMEDIA_TYPE_VIDEO, -1, -1, &decoder, 0);
    if (rc == AVERROR_STREAM_NOT_FOUND) return d.fail("has no video stream", rc);
    if (rc == AVERROR_DECODER_NOT_FOUND) {
        // The stream is there, its codec is not in this build of libavcodec: name it.
        const int any = av_find_best_stream(raw, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
        const char* name = any >= 0 ? avcodec_get_name(raw->streams[any]->codecpar->codec_id) : "unknown";
        return d.fail(std::string("has video in codec '") + name +
                          "', which this libavcodec cannot decode; convert it: ffmpeg -i IN -c:v libx264 OUT.mp4",
                      rc);
    }
    if (rc < 0) return d.fail("has no video stream extract can use", rc);
    d.stream_ = rc;
    AVStream* st = raw->streams[rc];
    d.time_base_s_ = av_q2d(st->time_base);
    d.codec_.reset(avcodec_alloc_context3(decoder));
    if (!d.codec_) return d.fail("cannot allocate a decoder", AVERROR(ENOMEM));
    if ((rc = avcodec_parameters_to_context(d.codec_.get(), st->codecpar)) < 0)
        return d.fail("has codec parameters FFmpeg refuses", rc);
    d.codec_->thread_count = 0;  // one per core, FFmpeg's choice; the pictures are the same
    if ((rc = avcodec_open2(d.codec_.get(), decoder, nullptr)) < 0)
        return d.fail(std::string("cannot open its '") + decoder->name + "' decoder", rc);
    d.frame_.reset(av_frame_alloc());
    d.packet_.reset(av_packet_alloc());
    if (!d.frame_ || !d.packet_) return d.fail("cannot allocate a frame", AVERROR(ENOMEM));

    VideoInfo& info = d.info_;
    info.container = raw->iformat->name;
    info.codec = avcodec_get_name(st->codecpar->codec_id);
    info.source_width = st->codecpar->width;
    info.source_height = st->codecpar->height;
    if (info.source_width <= 0 || info.source_height <= 0)
        return d.fail("has a video stream without a frame size", AVERROR_INVALIDDATA);
    if (options.scale_to) {
        info.width = options.scale_to->first;
        info.height = options.scale_to->second;
    } else {
        fit_inside(info.source_width, info.source_height, options.max_width, options.max_height, info.width,
                   info.height);
    }
    if (options.fps) {
        const AVRational r = av_d2q(*options.fps, 1000000);
        info.fps_num = r.num;
        info.fps_den = r.den;
        info.fps_from = "given";
    } else if (valid_rate(st->avg_frame_rate)) {
        info.fps_num = st->avg_frame_rate.num;
        info.fps_den = st->avg_frame_rate.den;
        info.fps_from = "average";
    } else if (valid_rate(st->r_frame_rate)) {
        info.fps_num = st->r_frame_rate.num;
        info.fps_den = st->r_frame_rate.den;
        info.fps_from = "real";
    } else {
        d.bad_data_ = true;
        return make_error("'" + path + "': the video states no frame rate; give one with --fps");
    }
    if (const uint8_t* m = av_stream_get_side_data(st, AV_PKT_DATA_DISPLAYMATRIX, nullptr)) {
        const double deg = av_display_rotation_get(reinterpret_cast<const int32_t*>(m));
        // FFmpeg gives the matrix's angle counter-clockwise; players (and the old "rotate" tag) say clockwise.
        if (std::isfinite(deg)) info.rotation_deg = std::fmod(360.0 - std::round(deg), 360.0);
    }
    info.interlaced = st->codecpar->field_order != AV_FIELD_UNKNOWN && st->codecpar->field_order != AV_FIELD_PROGRESSIVE;
    return d;
}

Expected<bool> VideoDecoder::read_frame(std::span<uint8_t> luma) {
    if (luma.size() < std::size_t(info_.width) * info_.height)
        return make_error("video read: buffer smaller than one frame of '" + path_ + "'");
    for (;;) {
        auto got = receive(luma);
        if (!got || *got) return got;
        if (draining_) return false;
        const int rc = av_read_frame(format_.get(), packet_.get());
        if (rc == AVERROR_EOF) {
            draining_ = true;
            avcodec_send_packet(codec_.get(), nullptr);  // flush the pictures the decoder holds
            continue;
        }
        if (rc < 0) return fail("cannot read frame " + std::to_string(next_), rc);
        if (packet_->stream_index != stream_) {
            av_packet_unref(packet_.get());
            continue;
        }
        // A packet cut short by the end of the file: the file is truncated there.
        const bool cut = (packet_->flags & AV_PKT_FLAG_CORRUPT) != 0;
        const int sent = avcodec_send_packet(codec_.get(), packet_.get());
        av_packet_unref(packet_.get());
        if (cut) return fail("frame " + std::to_string(next_) + " is truncated (the file ends inside it)",
                             AVERROR_INVALIDDATA);
        if (sent < 0 && sent != AVERROR(EAGAIN))
            return fail("frame " + std::to_string(next_) + " is corrupt", sent);
    }
}

Expected<bool> VideoDecoder::receive(std::span<uint8_t> luma) {
    const int rc = avcodec_receive_frame(codec_.get(), frame_.get());
    if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return false;
    if (rc < 0) return fail("frame " + std::to_string(next_) + " is corrupt", rc);
    if ((frame_->flags & AV_FRAME_FLAG_CORRUPT) || frame_->decode_error_flags) {
        av_frame_unref(frame_.get());
        return fail("frame " + std::to_string(next_) + " is corrupt (the decoder could not rebuild it)",
                    AVERROR_INVALIDDATA);
    }
    if (frame_->interlaced_frame) info_.interlaced = true;
    const int64_t pts = frame_->best_effort_timestamp;
    last_time_s_ = pts == AV_NOPTS_VALUE ? std::numeric_limits<double>::quiet_NaN() : pts * time_base_s_;
    const Status converted = convert(luma);
    av_frame_unref(frame_.get());
    if (!converted) return converted.error();
    ++next_;
    return true;
}

Status VideoDecoder::convert(std::span<uint8_t> luma) {
    const AVFrame& f = *frame_;
    if (f.width != info_.source_width || f.height != info_.source_height) {
        bad_data_ = true;
        return make_error("'" + path_ + "': frame " + std::to_string(next_) + " is " + std::to_string(f.width) + "x" +
                          std::to_string(f.height) + ", the stream " + std::to_string(info_.source_width) + "x" +
                          std::to_string(info_.source_height) + " (a size change mid-stream is not supported)");
    }
    const AVPixelFormat format = static_cast<AVPixelFormat>(f.format);
    const bool gray_plane = luma_plane_is_gray8(format);
    if (gray_plane && !info_.scaled()) {
        for (int y = 0; y < f.height; ++y)
            std::memcpy(luma.data() + std::size_t(y) * f.width, f.data[0] + std::ptrdiff_t(y) * f.linesize[0],
                        std::size_t(f.width));
        return {};
    }
    // Scaling, or another layout (RGB, 10-bit, packed YUV): swscale makes the 8-bit luma. A luma
    // plane that is already 8-bit is scaled as gray, so its values keep their range.
    const AVPixelFormat from = gray_plane ? AV_PIX_FMT_GRAY8 : format;
    sws_.reset(sws_getCachedContext(sws_.release(), f.width, f.height, from, info_.width, info_.height,
                                    AV_PIX_FMT_GRAY8, SWS_AREA, nullptr, nullptr, nullptr));
    if (!sws_) {
        bad_data_ = true;
        return make_error("'" + path_ + "': cannot convert its pixel format '" +
                          std::string(av_get_pix_fmt_name(format) ? av_get_pix_fmt_name(format) : "?") +
                          "' to 8-bit luma");
    }
    uint8_t* dst[4] = {luma.data(), nullptr, nullptr, nullptr};
    const int dst_stride[4] = {info_.width, 0, 0, 0};
    const uint8_t* const* src = f.data;
    const int* src_stride = f.linesize;
    if (sws_scale(sws_.get(), src, src_stride, 0, f.height, dst, dst_stride) != info_.height) {
        bad_data_ = false;
        return make_error("'" + path_ + "': frame " + std::to_string(next_) + " could not be scaled");
    }
    return {};
}

VideoFileSource::VideoFileSource(std::string path, VideoOpenOptions options, VideoDecoder decoder, VideoInfo info)
    : path_(std::move(path)), options_(std::move(options)), decoder_(std::move(decoder)), info_(std::move(info)) {}

Expected<VideoFileSource> VideoFileSource::open(const std::string& path, const VideoOpenOptions& options) {
    auto first = VideoDecoder::open(path, options);
    if (!first) return first.error();
    const VideoInfo& stated = first->info();
    if (stated.width < 1 || stated.height < 1 || stated.width > options.max_width || stated.height > options.max_height)
        return make_error("'" + path + "': --scale " + std::to_string(stated.width) + "x" + std::to_string(stated.height) +
                          " is outside this build's capacity of 1x1.." + std::to_string(options.max_width) + "x" +
                          std::to_string(options.max_height));
    // The counting pass: every frame decoded once, so a corrupt one is found before the
    // analysis starts, and the frame count and the intervals are known.
    std::vector<uint8_t> luma(std::size_t(stated.width) * stated.height);
    int64_t frames = 0;
    double first_s = 0, prev_s = 0, min_step_s = 1e300, max_step_s = 0;
    bool timed = true;
    for (;;) {
        auto got = first->read_frame(luma);
        if (!got) return got.error();
        if (!*got) break;
        if (++frames > options.max_frames)
            return make_error("'" + path + "' has more than " + std::to_string(options.max_frames) +
                              " frames, the longest take this build holds (EASECAM_MAX_TAKE_FRAMES); cut the "
                              "gesture out: ffmpeg -ss START -t SECONDS -i IN OUT.mp4");
        const double t = first->last_time_s();
        if (!std::isfinite(t)) timed = false;
        if (frames == 1) first_s = t;
        else if (timed) {
            min_step_s = std::min(min_step_s, t - prev_s);
            max_step_s = std::max(max_step_s, t - prev_s);
        }
        prev_s = t;
    }
    VideoInfo info = first->info();
    info.frames = frames;
    const double nominal_s = 1.0 / info.fps();
    // Phones vary the interval with the light; a frame more than 10% off the rate counts.
    if (timed && frames > 2 && (max_step_s > 1.1 * nominal_s || min_step_s < 0.9 * nominal_s)) {
        info.variable_frame_rate = true;
        // The container's figure may be a nominal rate (Matroska's default duration): the
        // timestamps' average maps the whole clip onto its real length.
        const double span_s = prev_s - first_s;
        if (!options.fps && span_s > 0) {
            const AVRational r = av_d2q((frames - 1) / span_s, 1000000);
            info.fps_num = r.num;
            info.fps_den = r.den;
            info.fps_from = "timestamps";
        }
        char text[400];
        std::snprintf(text, sizeof text,
                      "the video's frame rate varies (frame intervals %.1f..%.1f ms, %.3f fps on average over "
                      "%.2f s); the analysis takes every frame as 1/%.3f s (%s); for exact timing record at a "
                      "fixed rate, or convert: ffmpeg -i IN -fps_mode cfr -r %.0f OUT.mp4",
                      min_step_s * 1e3, max_step_s * 1e3, (frames - 1) / std::max(prev_s - first_s, 1e-9),
                      prev_s - first_s, info.fps(),
                      info.fps_from == "given" ? "--fps" : "the average of its timestamps", std::round(info.fps()));
        info.warnings.emplace_back(text);
    }
    if (info.rotation_deg != 0)
        info.warnings.push_back("the video asks to be shown rotated by " + std::to_string(int(info.rotation_deg)) +
                                " degrees clockwise (as phones record); the analysis reads the frames as stored, so "
                                "marker and window are in the stored orientation (the timing curve does not "
                                "depend on it)");
    if (info.interlaced)
        info.warnings.emplace_back("the video is interlaced; fast motion shows combing that the analysis reads "
                                   "as texture; deinterlace first for a cleaner speed: ffmpeg -i IN -vf yadif OUT.mp4");
    if (info.scaled())
        info.warnings.push_back("frames of " + std::to_string(info.source_width) + "x" + std::to_string(info.source_height) +
                                " are analysed at " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                                (options.scale_to ? std::string(" (--scale)")
                                                  : " (this build's capacity is " + std::to_string(options.max_width) +
                                                        "x" + std::to_string(options.max_height) +
                                                        "; --scale WxH chooses another size)") +
                                "; speeds and positions are in the analysed pixels");
    VideoFileSource src(path, options, std::move(first.value()), info);
    return src;
}

algo::Status VideoFileSource::frame(int index, algo::GrayFrame& out) {
    if (index < 0 || index >= info_.frames) {
        last_error_ = "frame index out of range";
        return {algo::StatusCode::kSourceFailed, "frame index out of range"};
    }
    if (luma_.empty()) luma_.resize(std::size_t(info_.width) * info_.height);
    // Going back (the analysis's second pass) starts a fresh decoder: the same pictures in the
    // same order as the counting pass, with no seek that a codec or container might round.
    if (decoder_.next_frame() > index) {
        auto again = VideoDecoder::open(path_, options_);
        if (!again) {
            last_error_ = again.error().message;
            bad_data_ = true;  // it opened a moment ago: the file changed under us
            return {algo::StatusCode::kSourceFailed, "cannot reopen the video"};
        }
        decoder_ = std::move(again.value());
    }
    while (decoder_.next_frame() <= index) {
        auto got = decoder_.read_frame(luma_);
        if (!got || !*got) {
            last_error_ = got ? "'" + path_ + "' ended before frame " + std::to_string(index) + " (it changed?)"
                              : got.error().message;
            bad_data_ = got ? true : decoder_.last_error_is_bad_data();
            return {algo::StatusCode::kSourceFailed, "cannot read a frame of the video"};
        }
    }
    out = {luma_.data(), info_.width, info_.height, info_.width};
    return algo::Status::success();
}

}  // namespace easecam::host
