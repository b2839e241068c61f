// A camera that plays a Y4M recording (read with the same media::Y4mReader as `easecam
// extract`): at its recorded rate, or as fast as the consumer takes frames. Frame i of the file
// is stamped start + i x period (plus any injected stalls) and has sequence number i, so
// injected drops show up exactly as a real camera's lost frames.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "easecam/common/fd.h"
#include "easecam/common/y4m.h"
#include "easecam/hal/camera.h"
#include "easecam/hal/clock.h"

namespace easecam::hal {

struct RecordedCameraOptions {
    std::string path;
    bool realtime = false;              // false: as fast as consumed
    std::vector<int32_t> drop_frames;   // file frames never delivered (the sequence skips them)
    struct Stall {
        int32_t before_frame = 0;       // file frame that comes late ...
        int32_t ms = 0;                 // ... by this much, and every frame after it too
    };
    std::vector<Stall> stalls;
};

// "3,17,18" -> drop_frames; "30:500,90:40" -> stalls. Errors name the bad item.
Expected<std::vector<int32_t>> parse_drop_list(const std::string& text);
Expected<std::vector<RecordedCameraOptions::Stall>> parse_stall_list(const std::string& text);

class RecordedCamera final : public Camera {
public:
    RecordedCamera(RecordedCameraOptions options, const Clock& clock);

    std::string describe() const override { return "recorded:" + options_.path; }
    // The granted format is the file's: its size and rate (the request is only compared).
    Expected<StreamFormat> open(const CameraRequest& request) override;
    Status start() override;
    void stop() override;
    int wait_fd() const override;
    int64_t next_due_ns() const override;
    Expected<FrameResult> next_frame(CameraFrame& out) override;
    void release(const CameraFrame& frame) override;
    std::string end_reason() const override { return end_reason_; }

    int64_t frame_count() const { return frame_count_; }
    int64_t start_ns() const { return start_ns_; }
    int64_t frame_period_ns() const { return format_.frame_period_ns(); }
    // The time frame `index` of the file is (or would be) stamped with.
    int64_t frame_time_ns(int64_t index) const;

private:
    static constexpr int kSlots = 3;
    bool dropped(int64_t index) const;
    Status arm_timer(int64_t due_ns);

    RecordedCameraOptions options_;
    const Clock& clock_;
    std::optional<media::Y4mReader> reader_;
    StreamFormat format_;
    int64_t frame_count_ = 0;
    int64_t next_index_ = 0;
    int64_t start_ns_ = 0;
    bool started_ = false;
    UniqueFd timer_;
    std::array<std::vector<uint8_t>, kSlots> slots_;
    std::array<bool, kSlots> busy_{};
    std::vector<uint8_t> skip_;
    std::string end_reason_;
};

}  // namespace easecam::hal
