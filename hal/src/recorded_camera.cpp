#include "easecam/hal/recorded_camera.h"

#include <sys/timerfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>

#include "easecam/algo/capacity.h"

namespace easecam::hal {

namespace {

bool parse_int(std::string_view s, int32_t& out) {
    if (s.empty()) return false;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && p == s.data() + s.size() && out >= 0;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
    std::vector<std::string_view> parts;
    std::size_t start = 0;
    while (start <= s.size()) {
        const std::size_t end = s.find(sep, start);
        parts.push_back(s.substr(start, end == std::string_view::npos ? s.size() - start : end - start));
        if (end == std::string_view::npos) break;
        start = end + 1;
    }
    return parts;
}

}  // namespace

Expected<std::vector<int32_t>> parse_drop_list(const std::string& text) {
    std::vector<int32_t> out;
    if (text.empty()) return out;
    for (std::string_view item : split(text, ',')) {
        int32_t v = 0;
        if (!parse_int(item, v))
            return make_error("bad frame number '" + std::string(item) + "' in drop list '" + text + "'");
        out.push_back(v);
    }
    std::sort(out.begin(), out.end());
    return out;
}

Expected<std::vector<RecordedCameraOptions::Stall>> parse_stall_list(const std::string& text) {
    std::vector<RecordedCameraOptions::Stall> out;
    if (text.empty()) return out;
    for (std::string_view item : split(text, ',')) {
        const auto parts = split(item, ':');
        RecordedCameraOptions::Stall st;
        if (parts.size() != 2 || !parse_int(parts[0], st.before_frame) || !parse_int(parts[1], st.ms))
            return make_error("bad stall '" + std::string(item) + "' (want FRAME:MS) in '" + text + "'");
        out.push_back(st);
    }
    // Stable: stalls before the same frame add up in any order, but the list prints back as given
    // (config_to_json), and a re-read must give the same configuration.
    std::stable_sort(out.begin(), out.end(),
                     [](const auto& a, const auto& b) { return a.before_frame < b.before_frame; });
    return out;
}

RecordedCamera::RecordedCamera(RecordedCameraOptions options, const Clock& clock)
    : options_(std::move(options)), clock_(clock) {
    std::sort(options_.drop_frames.begin(), options_.drop_frames.end());
}

Expected<StreamFormat> RecordedCamera::open(const CameraRequest&) {
    // A FIFO or a device given as the recording would block the open (and SIGTERM with it) or
    // never end: only a regular file is played, of any length.
    if (auto f = open_regular_file(options_.path); !f) return f.error();
    auto reader = media::Y4mReader::open(options_.path);
    if (!reader) return reader.error();
    const media::Y4mInfo& info = reader->info();
    // Before the frame buffers are allocated: a header-only file claiming 16384x16384 cost 1 GB.
    if (info.width > algo::kMaxWidth || info.height > algo::kMaxHeight)
        return make_error("'" + options_.path + "': frames of " + std::to_string(info.width) + "x" +
                          std::to_string(info.height) + " are larger than this build analyses (" +
                          std::to_string(algo::kMaxWidth) + "x" + std::to_string(algo::kMaxHeight) + ")");
    auto count = reader->count_frames();
    if (!count) return count.error();
    frame_count_ = count.value();
    format_.width = info.width;
    format_.height = info.height;
    format_.fps_num = info.fps_num;
    format_.fps_den = info.fps_den;
    format_.pixel_format = "Y4M " + info.chroma_tag;
    for (auto& slot : slots_) slot.assign(info.luma_bytes(), 0);
    skip_.assign(info.luma_bytes(), 0);
    reader_.emplace(std::move(reader.value()));
    if (options_.realtime) {
        timer_.reset(::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC));
        if (!timer_) return errno_error("cannot create timer for", options_.path);
    }
    return format_;
}

Status RecordedCamera::start() {
    if (!reader_) return make_error(describe() + ": start() before open()");
    if (Status s = reader_->seek(0); !s) return s;
    next_index_ = 0;
    start_ns_ = clock_.now_ns();
    started_ = true;
    busy_.fill(false);
    end_reason_.clear();
    if (options_.realtime) return arm_timer(start_ns_);
    return {};
}

void RecordedCamera::stop() { started_ = false; }

int RecordedCamera::wait_fd() const { return options_.realtime ? timer_.get() : -1; }

bool RecordedCamera::dropped(int64_t index) const {
    return std::binary_search(options_.drop_frames.begin(), options_.drop_frames.end(), index);
}

int64_t RecordedCamera::frame_time_ns(int64_t index) const {
    int64_t t = start_ns_ + index * format_.frame_period_ns();
    for (const auto& st : options_.stalls)
        if (st.before_frame <= index) t += int64_t{st.ms} * kNsPerMs;
    return t;
}

int64_t RecordedCamera::next_due_ns() const {
    if (!started_ || next_index_ >= frame_count_) return kNever;
    int64_t i = next_index_;
    while (i < frame_count_ && dropped(i)) ++i;
    return i < frame_count_ ? frame_time_ns(i) : kNever;
}

Status RecordedCamera::arm_timer(int64_t due_ns) {
    itimerspec spec{};
    const int64_t at = std::max<int64_t>(due_ns, 1);
    spec.it_value.tv_sec = at / kNsPerSecond;
    spec.it_value.tv_nsec = at % kNsPerSecond;
    if (::timerfd_settime(timer_.get(), TFD_TIMER_ABSTIME, &spec, nullptr) != 0)
        return errno_error("cannot arm timer for", options_.path);
    return {};
}

Expected<FrameResult> RecordedCamera::next_frame(CameraFrame& out) {
    if (!started_) return make_error(describe() + ": next_frame() while stopped");
    // Dropped frames are read past, as a camera's lost frames leave a gap in the sequence.
    while (next_index_ < frame_count_ && dropped(next_index_)) {
        auto got = reader_->read_frame(skip_);
        if (!got) return got.error();
        ++next_index_;
    }
    if (next_index_ >= frame_count_) {
        end_reason_ = "end of recording";
        return FrameResult::kEnded;
    }
    const int64_t due = frame_time_ns(next_index_);
    if (options_.realtime) {
        uint64_t expirations = 0;
        (void)!::read(timer_.get(), &expirations, sizeof expirations);
        if (clock_.now_ns() < due) {
            if (Status s = arm_timer(due); !s) return s.error();
            return FrameResult::kNotReady;
        }
    }
    int slot = -1;
    for (int i = 0; i < kSlots; ++i)
        if (!busy_[static_cast<std::size_t>(i)]) {
            slot = i;
            break;
        }
    if (slot < 0) return FrameResult::kNotReady;  // the consumer holds every buffer
    auto& buf = slots_[static_cast<std::size_t>(slot)];
    auto got = reader_->read_frame(buf);
    if (!got) return got.error();
    if (!got.value()) {
        end_reason_ = "end of recording";
        return FrameResult::kEnded;
    }
    busy_[static_cast<std::size_t>(slot)] = true;
    out.luma = {buf.data(), format_.width, format_.height, format_.width};
    out.timestamp_ns = due;
    out.sequence = static_cast<uint32_t>(next_index_);
    out.buffer = slot;
    ++next_index_;
    if (options_.realtime) {
        // After the last frame the timer fires at once, so that the consumer asks again and
        // learns that the recording is over (it may not ask by itself: found by the fault tests).
        const int64_t next = next_due_ns();
        if (Status s = arm_timer(next == kNever ? clock_.now_ns() : next); !s) return s.error();
    }
    return FrameResult::kFrame;
}

void RecordedCamera::release(const CameraFrame& frame) {
    if (frame.buffer >= 0 && frame.buffer < kSlots) busy_[static_cast<std::size_t>(frame.buffer)] = false;
}

}  // namespace easecam::hal
