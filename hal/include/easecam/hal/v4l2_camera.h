// V4L2 capture: mmap streaming, poll-driven. GREY, NV12 and YU12 frames are handed out in place
// (their first plane is the luma plane); YUYV luma is gathered into one preallocated buffer.
// Size and rate (VIDIOC_S_PARM) are requested and the granted values reported; lost frames show
// as gaps in the sequence numbers; a vanished device (ENODEV) ends the stream cleanly.
//
// Every system call goes through V4l2Sys, so tests drive the request/queue/dequeue/error logic
// with a fake device (tests/hal/fake_v4l2.h).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "easecam/hal/camera.h"

namespace easecam::hal {

// The calls the backend makes, with the signatures of the C library.
class V4l2Sys {
public:
    virtual ~V4l2Sys() = default;
    virtual int open(const char* path, int flags) = 0;
    virtual int close(int fd) = 0;
    virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
    virtual void* mmap(std::size_t length, int fd, off_t offset) = 0;  // PROT_READ|WRITE, SHARED
    virtual int munmap(void* address, std::size_t length) = 0;
};
V4l2Sys& system_v4l2();

struct V4l2Options {
    std::string device = "/dev/video0";
    std::string pixel_format = "auto";  // auto (GREY, YUYV, NV12, YU12 in that order) or one of them
    int buffers = 4;
};

class V4l2Camera final : public Camera {
public:
    explicit V4l2Camera(V4l2Options options, V4l2Sys& sys = system_v4l2());
    ~V4l2Camera() override;
    V4l2Camera(const V4l2Camera&) = delete;
    V4l2Camera& operator=(const V4l2Camera&) = delete;

    std::string describe() const override { return "v4l2:" + options_.device; }
    Expected<StreamFormat> open(const CameraRequest& request) override;
    Status start() override;
    void stop() override;
    int wait_fd() const override { return fd_; }
    Expected<FrameResult> next_frame(CameraFrame& out) override;
    void release(const CameraFrame& frame) override;
    std::string end_reason() const override { return end_reason_; }
    Status lock_exposure(bool locked) override;

    // The driver's card name (VIDIOC_QUERYCAP), for the log.
    const std::string& card() const { return card_; }

private:
    struct Buffer {
        void* data = nullptr;
        std::size_t length = 0;
    };
    Status xioctl(unsigned long request, void* arg, const char* name);
    void close_device();
    Status queue(uint32_t index);

    V4l2Options options_;
    V4l2Sys& sys_;
    int fd_ = -1;
    std::string card_;
    StreamFormat format_;
    uint32_t fourcc_ = 0;
    uint32_t bytes_per_line_ = 0;
    std::vector<Buffer> buffers_;
    std::vector<uint8_t> luma_;  // YUYV only
    bool streaming_ = false;
    bool gone_ = false;
    std::string end_reason_;
    // Exposure controls as found before a lock, restored by the unlock.
    bool exposure_locked_ = false;
    int saved_exposure_auto_ = -1;
    int saved_autogain_ = -1;
    bool used_3a_lock_ = false;
};

// "GREY" -> fourcc and back.
uint32_t fourcc_from_string(const std::string& s);
std::string fourcc_to_string(uint32_t fourcc);

}  // namespace easecam::hal
