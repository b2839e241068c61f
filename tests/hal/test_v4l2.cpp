// The V4L2 backend against a fake device behind hal::V4l2Sys: format negotiation, granted
// rate, buffer queueing, sequence numbers, YUYV luma, damaged frames, a vanished device.
#include <linux/videodev2.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "easecam/hal/v4l2_camera.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::hal;

namespace {

// A capture device with a format list, a queue of frames "captured" by the test and the
// kernel's buffer ownership rules (a buffer is the driver's between QBUF and DQBUF).
class FakeV4l2 final : public V4l2Sys {
public:
    std::vector<uint32_t> formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY};
    uint32_t max_width = 640, max_height = 480;
    bool has_timeperframe = true;
    uint32_t granted_fps = 25;
    uint32_t granted_buffers = 4;
    int fail_open_errno = 0;
    int dqbuf_errno = 0;  // set to ENODEV to unplug
    std::map<uint32_t, int> controls = {{V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_APERTURE_PRIORITY},
                                        {V4L2_CID_AUTOGAIN, 1}};

    struct Capture {
        uint32_t sequence;
        uint8_t value;
        bool error;
    };
    std::deque<Capture> pending;  // frames the "sensor" produced, waiting for a queued buffer

    // Observations.
    v4l2_format fmt{};
    std::vector<std::vector<uint8_t>> memory;
    std::vector<bool> queued;
    bool streaming = false;
    int opens = 0, closes = 0, maps = 0, unmaps = 0;
    std::vector<std::string> calls;

    int open(const char*, int) override {
        ++opens;
        if (fail_open_errno) return errno = fail_open_errno, -1;
        return 42;
    }
    int close(int) override { return ++closes, 0; }
    void* mmap(std::size_t length, int, off_t offset) override {
        ++maps;
        auto& m = memory.at(static_cast<std::size_t>(offset) / 0x10000);
        return m.size() >= length ? m.data() : MAP_FAILED;
    }
    int munmap(void*, std::size_t) override { return ++unmaps, 0; }

    int ioctl(int, unsigned long req, void* arg) override {
        switch (req) {
            case VIDIOC_QUERYCAP: {
                auto* c = static_cast<v4l2_capability*>(arg);
                std::strcpy(reinterpret_cast<char*>(c->card), "fake camera");
                c->capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
                return 0;
            }
            case VIDIOC_S_FMT: {
                calls.push_back("S_FMT");
                auto* f = static_cast<v4l2_format*>(arg);
                bool ok = false;
                for (uint32_t k : formats) ok = ok || k == f->fmt.pix.pixelformat;
                if (!ok) f->fmt.pix.pixelformat = formats.front();  // drivers substitute
                f->fmt.pix.width = std::min(f->fmt.pix.width, max_width);
                f->fmt.pix.height = std::min(f->fmt.pix.height, max_height);
                const uint32_t bpp = f->fmt.pix.pixelformat == V4L2_PIX_FMT_YUYV ? 2 : 1;
                f->fmt.pix.bytesperline = f->fmt.pix.width * bpp + 16;  // padded rows
                f->fmt.pix.sizeimage = f->fmt.pix.bytesperline * f->fmt.pix.height * 2;
                fmt = *f;
                return 0;
            }
            case VIDIOC_G_PARM: {
                auto* p = static_cast<v4l2_streamparm*>(arg);
                p->parm.capture.capability = has_timeperframe ? V4L2_CAP_TIMEPERFRAME : 0;
                return 0;
            }
            case VIDIOC_S_PARM: {
                auto* p = static_cast<v4l2_streamparm*>(arg);
                calls.push_back("S_PARM " + std::to_string(p->parm.capture.timeperframe.denominator) + "/" +
                                std::to_string(p->parm.capture.timeperframe.numerator));
                p->parm.capture.timeperframe = {1, granted_fps};
                return 0;
            }
            case VIDIOC_REQBUFS: {
                auto* r = static_cast<v4l2_requestbuffers*>(arg);
                r->count = std::min(r->count, granted_buffers);
                memory.assign(r->count, std::vector<uint8_t>(fmt.fmt.pix.sizeimage));
                queued.assign(r->count, false);
                return 0;
            }
            case VIDIOC_QUERYBUF: {
                auto* b = static_cast<v4l2_buffer*>(arg);
                if (b->index >= memory.size()) return errno = EINVAL, -1;
                b->length = static_cast<uint32_t>(memory[b->index].size());
                b->m.offset = b->index * 0x10000;
                return 0;
            }
            case VIDIOC_QBUF: {
                auto* b = static_cast<v4l2_buffer*>(arg);
                if (b->index >= queued.size() || queued[b->index]) return errno = EINVAL, -1;
                queued[b->index] = true;
                return 0;
            }
            case VIDIOC_STREAMON: streaming = true; return 0;
            case VIDIOC_STREAMOFF:
                streaming = false;
                queued.assign(queued.size(), false);
                return 0;
            case VIDIOC_DQBUF: {
                if (dqbuf_errno) return errno = dqbuf_errno, -1;
                if (!streaming || pending.empty()) return errno = EAGAIN, -1;
                std::size_t i = 0;
                while (i < queued.size() && !queued[i]) ++i;
                if (i == queued.size()) return errno = EAGAIN, -1;  // all buffers are with us
                const Capture c = pending.front();
                pending.pop_front();
                queued[i] = false;
                fill(memory[i], c.value);
                auto* b = static_cast<v4l2_buffer*>(arg);
                b->index = static_cast<uint32_t>(i);
                b->sequence = c.sequence;
                b->timestamp = {static_cast<time_t>(c.sequence / 25), static_cast<suseconds_t>(c.sequence % 25 * 40000)};
                b->flags = c.error ? V4L2_BUF_FLAG_ERROR : 0;
                return 0;
            }
            case VIDIOC_G_CTRL: {
                auto* c = static_cast<v4l2_control*>(arg);
                auto it = controls.find(c->id);
                if (it == controls.end()) return errno = EINVAL, -1;
                c->value = it->second;
                return 0;
            }
            case VIDIOC_S_CTRL: {
                auto* c = static_cast<v4l2_control*>(arg);
                auto it = controls.find(c->id);
                if (it == controls.end()) return errno = EINVAL, -1;
                it->second = c->value;
                return 0;
            }
        }
        return errno = ENOTTY, -1;
    }

    // Luma = value + x (so the test can tell the luma bytes from chroma), chroma = 0x80.
    void fill(std::vector<uint8_t>& m, uint8_t value) const {
        const bool yuyv = fmt.fmt.pix.pixelformat == V4L2_PIX_FMT_YUYV;
        for (uint32_t y = 0; y < fmt.fmt.pix.height; ++y)
            for (uint32_t x = 0; x < fmt.fmt.pix.width; ++x) {
                uint8_t* row = m.data() + y * fmt.fmt.pix.bytesperline;
                if (yuyv) {
                    row[2 * x] = static_cast<uint8_t>(value + x);
                    row[2 * x + 1] = 0x80;
                } else {
                    row[x] = static_cast<uint8_t>(value + x);
                }
            }
    }
    std::size_t queued_count() const {
        std::size_t n = 0;
        for (bool q : queued) n += q;
        return n;
    }
};

CameraRequest request_160x120_30() { return {160, 120, 30, 1}; }

}  // namespace

TEST_GROUP(V4l2) {
    FakeV4l2 dev;
};

TEST(V4l2, NegotiatesFormatAndReportsGrantedRate) {
    dev.formats = {V4L2_PIX_FMT_YUYV};  // GREY is asked first and substituted: YUYV is next
    V4l2Camera cam({"/dev/video7", "auto", 4}, dev);
    auto f = cam.open(request_160x120_30());
    CHECK_TRUE_TEXT(f.ok(), f.ok() ? "" : f.error().message.c_str());
    STRCMP_EQUAL("YUYV", f->pixel_format.c_str());
    CHECK_EQUAL(160, f->width);
    CHECK_EQUAL(25, f->fps_num);  // asked for 30, the driver granted 25
    CHECK_EQUAL(1, f->fps_den);
    CHECK_EQUAL(4, dev.maps);
    STRCMP_EQUAL("fake camera", cam.card().c_str());
    bool asked_30 = false;
    for (auto& c : dev.calls) asked_30 = asked_30 || c == "S_PARM 30/1";
    CHECK_TRUE(asked_30);
}

TEST(V4l2, GreyFramesAreHandedOutInPlaceWithSequence) {
    V4l2Camera cam({"/dev/video7", "GREY", 4}, dev);
    CHECK(cam.open(request_160x120_30()).ok());
    CHECK(cam.start().ok());
    CHECK_EQUAL(4u, dev.queued_count());
    CameraFrame fr;
    auto r = cam.next_frame(fr);
    CHECK(r.ok() && r.value() == FrameResult::kNotReady);
    dev.pending = {{0, 10, false}, {1, 20, false}, {3, 30, false}};  // frame 2 lost
    uint32_t seqs[3];
    for (int i = 0; i < 3; ++i) {
        r = cam.next_frame(fr);
        CHECK(r.ok() && r.value() == FrameResult::kFrame);
        seqs[i] = fr.sequence;
        CHECK_EQUAL(160 + 16, fr.luma.stride);  // the driver's padded rows, no copy
        CHECK_EQUAL(static_cast<uint8_t>(10 * (i + 1) + 5), fr.luma.at(5, 7));
        cam.release(fr);
    }
    CHECK_EQUAL(0u, seqs[0]);
    CHECK_EQUAL(3u, seqs[2]);
    CHECK_EQUAL(4u, dev.queued_count());  // every buffer went back to the driver
}

TEST(V4l2, YuyvLumaIsGathered) {
    dev.formats = {V4L2_PIX_FMT_YUYV};
    V4l2Camera cam({"/dev/video7", "YUYV", 4}, dev);
    CHECK(cam.open(request_160x120_30()).ok());
    CHECK(cam.start().ok());
    dev.pending = {{0, 50, false}};
    CameraFrame fr;
    auto r = cam.next_frame(fr);
    CHECK(r.ok() && r.value() == FrameResult::kFrame);
    CHECK_EQUAL(160, fr.luma.stride);
    for (int x = 0; x < 160; x += 37) CHECK_EQUAL(static_cast<uint8_t>(50 + x), fr.luma.at(x, 119));
}

TEST(V4l2, DamagedFramesAreRequeuedAndHeldBuffersStall) {
    V4l2Camera cam({"/dev/video7", "GREY", 2}, dev);
    dev.granted_buffers = 2;
    CHECK(cam.open(request_160x120_30()).ok());
    CHECK(cam.start().ok());
    dev.pending = {{0, 1, true}, {1, 2, false}, {2, 3, false}, {3, 4, false}};
    CameraFrame a, b, c;
    CHECK(cam.next_frame(a).value() == FrameResult::kFrame);
    CHECK_EQUAL(1u, a.sequence);  // frame 0 was damaged: skipped, its buffer requeued
    CHECK(cam.next_frame(b).value() == FrameResult::kFrame);
    CHECK(cam.next_frame(c).value() == FrameResult::kNotReady);  // we hold both buffers
    cam.release(a);
    CHECK(cam.next_frame(c).value() == FrameResult::kFrame);
    CHECK_EQUAL(3u, c.sequence);
}

TEST(V4l2, VanishedDeviceEndsTheStream) {
    V4l2Camera cam({"/dev/video7", "GREY", 4}, dev);
    CHECK(cam.open(request_160x120_30()).ok());
    CHECK(cam.start().ok());
    dev.dqbuf_errno = ENODEV;
    CameraFrame fr;
    auto r = cam.next_frame(fr);
    CHECK(r.ok() && r.value() == FrameResult::kEnded);
    CHECK(cam.end_reason().find("vanished") != std::string::npos);
    cam.stop();
    CHECK_TRUE(dev.streaming);  // no STREAMOFF on a device that is gone
}

TEST(V4l2, OpenErrorsNameTheDevice) {
    dev.fail_open_errno = ENOENT;
    V4l2Camera cam({"/dev/video9", "auto", 4}, dev);
    auto f = cam.open(request_160x120_30());
    CHECK_FALSE(f.ok());
    CHECK(f.error().message.find("/dev/video9") != std::string::npos);
    dev.fail_open_errno = 0;
    dev.formats = {V4L2_PIX_FMT_MJPEG};
    V4l2Camera cam2({"/dev/video9", "auto", 4}, dev);
    auto f2 = cam2.open(request_160x120_30());
    CHECK_FALSE(f2.ok());
    CHECK(f2.error().message.find("none of the pixel formats") != std::string::npos);
    V4l2Camera cam3({"/dev/video9", "MJPG", 4}, dev);
    CHECK_FALSE(cam3.open(request_160x120_30()).ok());
}

TEST(V4l2, ExposureIsLockedAndRestored) {
    V4l2Camera cam({"/dev/video7", "GREY", 4}, dev);
    CHECK(cam.open(request_160x120_30()).ok());
    CHECK(cam.lock_exposure(true).ok());
    CHECK_EQUAL(V4L2_EXPOSURE_MANUAL, dev.controls[V4L2_CID_EXPOSURE_AUTO]);
    CHECK_EQUAL(0, dev.controls[V4L2_CID_AUTOGAIN]);
    CHECK(cam.lock_exposure(false).ok());
    CHECK_EQUAL(V4L2_EXPOSURE_APERTURE_PRIORITY, dev.controls[V4L2_CID_EXPOSURE_AUTO]);
    CHECK_EQUAL(1, dev.controls[V4L2_CID_AUTOGAIN]);
}

TEST(V4l2, DestructorUnmapsAndCloses) {
    {
        V4l2Camera cam({"/dev/video7", "GREY", 4}, dev);
        CHECK(cam.open(request_160x120_30()).ok());
        CHECK(cam.start().ok());
    }
    CHECK_EQUAL(4, dev.unmaps);
    CHECK_EQUAL(1, dev.closes);
    CHECK_FALSE(dev.streaming);
}
