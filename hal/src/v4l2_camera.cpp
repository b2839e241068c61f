#include "easecam/hal/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "easecam/common/fd.h"
#include "easecam/hal/clock.h"

namespace easecam::hal {

namespace {

class SystemV4l2 final : public V4l2Sys {
public:
    int open(const char* path, int flags) override { return ::open(path, flags); }
    int close(int fd) override { return ::close(fd); }
    int ioctl(int fd, unsigned long request, void* arg) override { return ::ioctl(fd, request, arg); }
    void* mmap(std::size_t length, int fd, off_t offset) override {
        return ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, offset);
    }
    int munmap(void* address, std::size_t length) override { return ::munmap(address, length); }
};

constexpr uint32_t kFormats[] = {V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_YUV420};

bool supported(uint32_t f) {
    for (uint32_t k : kFormats)
        if (k == f) return true;
    return false;
}

}  // namespace

V4l2Sys& system_v4l2() {
    static SystemV4l2 sys;
    return sys;
}

uint32_t fourcc_from_string(const std::string& s) {
    if (s.size() != 4) return 0;
    return v4l2_fourcc(s[0], s[1], s[2], s[3]);
}

std::string fourcc_to_string(uint32_t f) {
    std::string s(4, ' ');
    for (int i = 0; i < 4; ++i) s[static_cast<std::size_t>(i)] = static_cast<char>((f >> (8 * i)) & 0xff);
    return s;
}

V4l2Camera::V4l2Camera(V4l2Options options, V4l2Sys& sys) : options_(std::move(options)), sys_(sys) {}

V4l2Camera::~V4l2Camera() { close_device(); }

Status V4l2Camera::xioctl(unsigned long request, void* arg, const char* name) {
    int r;
    do r = sys_.ioctl(fd_, request, arg);
    while (r < 0 && errno == EINTR);
    if (r < 0) return errno_error(std::string(name) + " failed on", options_.device);
    return {};
}

void V4l2Camera::close_device() {
    if (fd_ < 0) return;
    if (streaming_ && !gone_) {
        int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        sys_.ioctl(fd_, VIDIOC_STREAMOFF, &type);
    }
    streaming_ = false;
    for (Buffer& b : buffers_)
        if (b.data) sys_.munmap(b.data, b.length);
    buffers_.clear();
    sys_.close(fd_);
    fd_ = -1;
}

Expected<StreamFormat> V4l2Camera::open(const CameraRequest& request) {
    close_device();
    gone_ = false;
    end_reason_.clear();
    fd_ = sys_.open(options_.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) return errno_error("cannot open camera", options_.device);

    v4l2_capability cap{};
    if (Status s = xioctl(VIDIOC_QUERYCAP, &cap, "VIDIOC_QUERYCAP"); !s) return s.error();
    card_ = reinterpret_cast<const char*>(cap.card);
    const uint32_t caps = (cap.capabilities & V4L2_CAP_DEVICE_CAPS) ? cap.device_caps : cap.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE))
        return make_error(options_.device + " (" + card_ + ") is not a single-planar video capture device");
    if (!(caps & V4L2_CAP_STREAMING))
        return make_error(options_.device + " (" + card_ + ") does not support streaming I/O");

    // Pixel format: the configured one, or the first of ours the driver accepts as is.
    std::vector<uint32_t> wanted;
    if (options_.pixel_format == "auto") wanted.assign(std::begin(kFormats), std::end(kFormats));
    else {
        const uint32_t f = fourcc_from_string(options_.pixel_format);
        if (!supported(f))
            return make_error("camera pixel format '" + options_.pixel_format +
                              "' is not supported (GREY, YUYV, NV12, YU12)");
        wanted.push_back(f);
    }
    v4l2_format fmt{};
    bool found = false;
    for (uint32_t f : wanted) {
        fmt = {};
        fmt.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        fmt.fmt.pix.width = static_cast<uint32_t>(request.width);
        fmt.fmt.pix.height = static_cast<uint32_t>(request.height);
        fmt.fmt.pix.pixelformat = f;
        fmt.fmt.pix.field = V4L2_FIELD_NONE;
        if (sys_.ioctl(fd_, VIDIOC_S_FMT, &fmt) < 0) {
            if (errno == EBUSY) return errno_error("VIDIOC_S_FMT failed on", options_.device);
            continue;
        }
        if (fmt.fmt.pix.pixelformat == f) {
            found = true;
            break;
        }
    }
    if (!found)
        return make_error(options_.device + " (" + card_ + ") offers none of the pixel formats " +
                          (options_.pixel_format == "auto" ? "GREY, YUYV, NV12, YU12" : options_.pixel_format));
    if (fmt.fmt.pix.field != V4L2_FIELD_NONE && fmt.fmt.pix.field != V4L2_FIELD_ANY)
        return make_error(options_.device + " delivers interlaced frames; only progressive is supported");
    fourcc_ = fmt.fmt.pix.pixelformat;
    format_.width = static_cast<int>(fmt.fmt.pix.width);
    format_.height = static_cast<int>(fmt.fmt.pix.height);
    format_.pixel_format = fourcc_to_string(fourcc_);
    const uint32_t min_line = fourcc_ == V4L2_PIX_FMT_YUYV ? fmt.fmt.pix.width * 2 : fmt.fmt.pix.width;
    bytes_per_line_ = std::max(fmt.fmt.pix.bytesperline, min_line);

    // Frame rate: ask; whatever the driver grants is what we report.
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    format_.fps_num = request.fps_num;
    format_.fps_den = request.fps_den;
    if (sys_.ioctl(fd_, VIDIOC_G_PARM, &parm) == 0 && (parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
        parm.parm.capture.timeperframe.numerator = static_cast<uint32_t>(request.fps_den);
        parm.parm.capture.timeperframe.denominator = static_cast<uint32_t>(request.fps_num);
        if (Status s = xioctl(VIDIOC_S_PARM, &parm, "VIDIOC_S_PARM"); !s) return s.error();
        const auto& tpf = parm.parm.capture.timeperframe;
        if (tpf.numerator > 0 && tpf.denominator > 0) {
            format_.fps_num = static_cast<int>(tpf.denominator);
            format_.fps_den = static_cast<int>(tpf.numerator);
        }
    }

    v4l2_requestbuffers req{};
    req.count = static_cast<uint32_t>(options_.buffers);
    req.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    req.memory = V4L2_MEMORY_MMAP;
    if (Status s = xioctl(VIDIOC_REQBUFS, &req, "VIDIOC_REQBUFS"); !s) return s.error();
    if (req.count < 2) return make_error(options_.device + ": the driver granted fewer than 2 buffers");
    buffers_.resize(req.count);
    for (uint32_t i = 0; i < req.count; ++i) {
        v4l2_buffer b{};
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        b.index = i;
        if (Status s = xioctl(VIDIOC_QUERYBUF, &b, "VIDIOC_QUERYBUF"); !s) return s.error();
        void* p = sys_.mmap(b.length, fd_, static_cast<off_t>(b.m.offset));
        if (p == MAP_FAILED) return errno_error("cannot map buffers of", options_.device);
        buffers_[i] = {p, b.length};
        const std::size_t need = std::size_t{bytes_per_line_} * fmt.fmt.pix.height;
        if (b.length < need) return make_error(options_.device + ": buffer smaller than one frame");
    }
    if (fourcc_ == V4L2_PIX_FMT_YUYV) luma_.assign(static_cast<std::size_t>(format_.width) * format_.height, 0);
    return format_;
}

Status V4l2Camera::queue(uint32_t index) {
    v4l2_buffer b{};
    b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    b.memory = V4L2_MEMORY_MMAP;
    b.index = index;
    return xioctl(VIDIOC_QBUF, &b, "VIDIOC_QBUF");
}

Status V4l2Camera::start() {
    if (fd_ < 0) return make_error(describe() + ": start() before open()");
    if (streaming_) return {};
    for (uint32_t i = 0; i < buffers_.size(); ++i)
        if (Status s = queue(i); !s) return s;
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (Status s = xioctl(VIDIOC_STREAMON, &type, "VIDIOC_STREAMON"); !s) return s;
    streaming_ = true;
    return {};
}

void V4l2Camera::stop() {
    if (!streaming_) return;
    if (!gone_) {
        int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        sys_.ioctl(fd_, VIDIOC_STREAMOFF, &type);  // also returns every buffer to us
    }
    streaming_ = false;
}

Expected<FrameResult> V4l2Camera::next_frame(CameraFrame& out) {
    if (gone_) return FrameResult::kEnded;
    if (!streaming_) return make_error(describe() + ": next_frame() while stopped");
    for (;;) {
        v4l2_buffer b{};
        b.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        b.memory = V4L2_MEMORY_MMAP;
        const int r = sys_.ioctl(fd_, VIDIOC_DQBUF, &b);
        if (r < 0) {
            if (errno == EINTR) continue;
            if (errno == EAGAIN) return FrameResult::kNotReady;
            if (errno == ENODEV || errno == ENXIO || errno == EIO) {
                gone_ = true;
                end_reason_ = options_.device + " vanished (" + std::strerror(errno) + ")";
                return FrameResult::kEnded;
            }
            return errno_error("VIDIOC_DQBUF failed on", options_.device);
        }
        if (b.index >= buffers_.size()) return make_error(options_.device + ": driver returned a bad buffer index");
        if (b.flags & V4L2_BUF_FLAG_ERROR) {  // a damaged frame: give it back, count it lost
            if (Status s = queue(b.index); !s) return s.error();
            continue;
        }
        const auto* base = static_cast<const uint8_t*>(buffers_[b.index].data);
        if (fourcc_ == V4L2_PIX_FMT_YUYV) {
            // Luma is every other byte: gathered into one buffer (the only copy we make).
            for (int y = 0; y < format_.height; ++y) {
                const uint8_t* src = base + static_cast<std::size_t>(y) * bytes_per_line_;
                uint8_t* dst = luma_.data() + static_cast<std::size_t>(y) * format_.width;
                for (int x = 0; x < format_.width; ++x) dst[x] = src[2 * x];
            }
            out.luma = {luma_.data(), format_.width, format_.height, format_.width};
        } else {
            out.luma = {base, format_.width, format_.height, static_cast<int>(bytes_per_line_)};
        }
        out.timestamp_ns = static_cast<int64_t>(b.timestamp.tv_sec) * kNsPerSecond +
                           static_cast<int64_t>(b.timestamp.tv_usec) * 1000;
        out.sequence = b.sequence;
        out.buffer = static_cast<int>(b.index);
        return FrameResult::kFrame;
    }
}

void V4l2Camera::release(const CameraFrame& frame) {
    if (!streaming_ || gone_ || frame.buffer < 0) return;
    (void)queue(static_cast<uint32_t>(frame.buffer));
}

Status V4l2Camera::lock_exposure(bool locked) {
    if (fd_ < 0 || locked == exposure_locked_) return {};
    const auto get = [&](uint32_t id, int& value) {
        v4l2_control c{};
        c.id = id;
        if (sys_.ioctl(fd_, VIDIOC_G_CTRL, &c) != 0) return false;
        value = c.value;
        return true;
    };
    const auto set = [&](uint32_t id, int value) {
        v4l2_control c{};
        c.id = id;
        c.value = value;
        return sys_.ioctl(fd_, VIDIOC_S_CTRL, &c) == 0;
    };
    if (locked) {
        // Sensors with a 3A lock hold exposure exactly where it is; otherwise switch the auto
        // controls off, which keeps the current values on UVC and most sensor drivers.
        int dummy = 0;
        used_3a_lock_ = get(V4L2_CID_3A_LOCK, dummy) && set(V4L2_CID_3A_LOCK, V4L2_LOCK_EXPOSURE);
        if (!used_3a_lock_) {
            saved_exposure_auto_ = -1;
            saved_autogain_ = -1;
            int v = 0;
            if (get(V4L2_CID_EXPOSURE_AUTO, v) && v != V4L2_EXPOSURE_MANUAL && set(V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL))
                saved_exposure_auto_ = v;
            if (get(V4L2_CID_AUTOGAIN, v) && v != 0 && set(V4L2_CID_AUTOGAIN, 0)) saved_autogain_ = v;
        }
    } else {
        if (used_3a_lock_) set(V4L2_CID_3A_LOCK, 0);
        if (saved_exposure_auto_ >= 0) set(V4L2_CID_EXPOSURE_AUTO, saved_exposure_auto_);
        if (saved_autogain_ >= 0) set(V4L2_CID_AUTOGAIN, saved_autogain_);
    }
    exposure_locked_ = locked;
    return {};
}

}  // namespace easecam::hal
