// Camera: a stream of 8-bit luma frames, each stamped with its capture time and the driver's
// sequence number (a gap in the sequence is a frame the camera lost). Backends: V4L2, libcamera,
// a recorded Y4M file.
//
// Use: open() (size and rate requested, granted values returned) -> start() -> when wait_fd()
// is readable (or at once when it is -1) next_frame() -> ... release() each frame -> stop().
// next_frame() and release() are the per-frame path: they allocate nothing.
#pragma once

#include <cstdint>
#include <string>

#include "easecam/algo/image.h"
#include "easecam/common/expected.h"

namespace easecam::hal {

struct CameraRequest {
    int width = 160;
    int height = 120;
    int fps_num = 30;  // frames per second = fps_num / fps_den
    int fps_den = 1;
};

struct StreamFormat {
    int width = 0;
    int height = 0;
    int fps_num = 0;
    int fps_den = 1;
    std::string pixel_format;  // "GREY", "YUYV", "NV12", "YU12", "YUV420", "Y4M mono", ...
    int64_t frame_period_ns() const {
        return fps_num > 0 ? int64_t{1000000000} * fps_den / fps_num : 0;
    }
};

struct CameraFrame {
    algo::GrayFrame luma;      // valid until release()
    int64_t timestamp_ns = 0;  // capture time, CLOCK_MONOTONIC (or the simulation's clock)
    uint32_t sequence = 0;     // consecutive unless frames were lost
    int buffer = -1;           // the backend's handle for release()
};

enum class FrameResult {
    kFrame,     // `out` holds a frame
    kNotReady,  // nothing yet: wait on wait_fd() (or the next due time)
    kEnded,     // the stream is over: end of the recording, or the device is gone (end_reason())
};

class Camera {
public:
    virtual ~Camera() = default;
    virtual std::string describe() const = 0;  // "v4l2:/dev/video0", "recorded:take.y4m"
    virtual Expected<StreamFormat> open(const CameraRequest& request) = 0;
    virtual Status start() = 0;
    virtual void stop() = 0;
    // Readable when a frame may be ready; -1 means "ask at once" (a file read as fast as the
    // consumer takes frames). next_due_ns() is the time of the next frame when the backend
    // knows it (a recorded file played in real time), else hal::kNever.
    virtual int wait_fd() const = 0;
    virtual int64_t next_due_ns() const;
    virtual Expected<FrameResult> next_frame(CameraFrame& out) = 0;
    virtual void release(const CameraFrame& frame) = 0;
    // Why next_frame() returned kEnded ("device vanished", "end of recording").
    virtual std::string end_reason() const { return {}; }
    // Auto-exposure and gain held at their current values (during a take a brightness step
    // would read as motion), or released again. A no-op where the camera has no such control.
    virtual Status lock_exposure(bool locked);
};

}  // namespace easecam::hal
