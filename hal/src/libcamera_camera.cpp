// Built only when libcamera-dev was found (hal/CMakeLists.txt).
#include "easecam/hal/libcamera_camera.h"

#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstring>
#include <mutex>
#include <vector>

#include <libcamera/libcamera.h>

#include "easecam/common/fd.h"
#include "easecam/hal/clock.h"

namespace easecam::hal {

namespace {

namespace lc = libcamera;

class LibcameraCamera final : public Camera {
public:
    explicit LibcameraCamera(LibcameraOptions options) : options_(std::move(options)) {}
    ~LibcameraCamera() override { shutdown(); }

    std::string describe() const override {
        return "libcamera:" + (camera_ ? camera_->id() : (options_.camera_id.empty() ? "first" : options_.camera_id));
    }

    Expected<StreamFormat> open(const CameraRequest& request) override {
        shutdown();
        manager_ = std::make_unique<lc::CameraManager>();
        if (manager_->start() != 0) return make_error("libcamera: cannot start the camera manager");
        manager_started_ = true;
        if (options_.camera_id.empty()) {
            auto cams = manager_->cameras();
            if (cams.empty()) return make_error("libcamera: no camera found");
            camera_ = cams.front();
        } else {
            camera_ = manager_->get(options_.camera_id);
            if (!camera_) return make_error("libcamera: no camera with id '" + options_.camera_id + "'");
        }
        if (camera_->acquire() != 0) return make_error("libcamera: camera '" + camera_->id() + "' is in use");
        acquired_ = true;
        camera_->disconnected.connect(this, &LibcameraCamera::on_disconnected);

        config_ = camera_->generateConfiguration({lc::StreamRole::VideoRecording});
        if (!config_ || config_->empty()) return make_error("libcamera: no video configuration for " + camera_->id());
        lc::StreamConfiguration& sc = config_->at(0);
        sc.pixelFormat = lc::formats::YUV420;
        sc.size = {static_cast<unsigned>(request.width), static_cast<unsigned>(request.height)};
        sc.bufferCount = static_cast<unsigned>(options_.buffers);
        if (config_->validate() == lc::CameraConfiguration::Invalid)
            return make_error("libcamera: " + camera_->id() + " refuses a YUV420 stream of " +
                              std::to_string(request.width) + "x" + std::to_string(request.height));
        if (sc.pixelFormat != lc::formats::YUV420)
            return make_error("libcamera: " + camera_->id() + " offers no YUV420 stream (got " +
                              sc.pixelFormat.toString() + ")");
        if (camera_->configure(config_.get()) != 0) return make_error("libcamera: cannot configure " + camera_->id());
        stream_ = sc.stream();
        format_.width = static_cast<int>(sc.size.width);
        format_.height = static_cast<int>(sc.size.height);
        format_.fps_num = request.fps_num;
        format_.fps_den = request.fps_den;
        format_.pixel_format = "YUV420";
        stride_ = static_cast<int>(sc.stride);

        allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
        if (allocator_->allocate(stream_) < 0) return make_error("libcamera: cannot allocate buffers");
        const auto& buffers = allocator_->buffers(stream_);
        if (buffers.size() > kMaxRequests) return make_error("libcamera: too many buffers");
        for (std::size_t i = 0; i < buffers.size(); ++i) {
            const lc::FrameBuffer::Plane& plane = buffers[i]->planes()[0];
            const std::size_t length = plane.offset + plane.length;
            void* p = ::mmap(nullptr, length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
            if (p == MAP_FAILED) return errno_error("cannot map a buffer of", describe());
            maps_.push_back({p, length, plane.offset});
            std::unique_ptr<lc::Request> req = camera_->createRequest(i);
            if (!req || req->addBuffer(stream_, buffers[i].get()) != 0)
                return make_error("libcamera: cannot create requests");
            requests_.push_back(std::move(req));
        }
        event_.reset(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
        if (!event_) return errno_error("cannot create eventfd for", describe());
        camera_->requestCompleted.connect(this, &LibcameraCamera::on_completed);
        return format_;
    }

    Status start() override {
        if (!camera_ || !config_) return make_error(describe() + ": start() before open()");
        const int64_t period_us = int64_t{1000000} * format_.fps_den / std::max(format_.fps_num, 1);
        lc::ControlList controls(camera_->controls());
        controls.set(lc::controls::FrameDurationLimits, {period_us, period_us});
        if (camera_->start(&controls) != 0) return make_error("libcamera: cannot start " + camera_->id());
        running_ = true;
        for (auto& r : requests_)
            if (camera_->queueRequest(r.get()) != 0) return make_error("libcamera: cannot queue a request");
        return {};
    }

    void stop() override {
        if (running_ && camera_) camera_->stop();
        running_ = false;
        std::lock_guard<std::mutex> lock(mutex_);
        head_ = tail_ = 0;
    }

    int wait_fd() const override { return event_.get(); }

    Expected<FrameResult> next_frame(CameraFrame& out) override {
        uint64_t count = 0;
        (void)!::read(event_.get(), &count, sizeof count);
        lc::Request* req = nullptr;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (head_ != tail_) {
                req = ring_[tail_ % kMaxRequests];
                ++tail_;
            }
        }
        if (!req) {
            if (gone_) {
                end_reason_ = "camera " + (camera_ ? camera_->id() : std::string()) + " disconnected";
                return FrameResult::kEnded;
            }
            return FrameResult::kNotReady;
        }
        if (req->status() != lc::Request::RequestComplete) {
            requeue(req);
            return FrameResult::kNotReady;
        }
        lc::FrameBuffer* fb = req->findBuffer(stream_);
        const lc::FrameMetadata& md = fb->metadata();
        if (md.status != lc::FrameMetadata::FrameSuccess) {
            requeue(req);
            return FrameResult::kNotReady;
        }
        const Map& m = maps_[req->cookie()];
        if (const auto t = req->metadata().get(lc::controls::ExposureTime)) last_exposure_us_ = *t;
        if (const auto g = req->metadata().get(lc::controls::AnalogueGain)) last_gain_ = *g;
        out.luma = {static_cast<const uint8_t*>(m.data) + m.offset, format_.width, format_.height, stride_};
        out.timestamp_ns = static_cast<int64_t>(md.timestamp);
        out.sequence = md.sequence;
        out.buffer = static_cast<int>(req->cookie());
        return FrameResult::kFrame;
    }

    void release(const CameraFrame& frame) override {
        if (frame.buffer < 0 || static_cast<std::size_t>(frame.buffer) >= requests_.size()) return;
        requeue(requests_[static_cast<std::size_t>(frame.buffer)].get());
    }

    std::string end_reason() const override { return end_reason_; }

    // Freezes exposure and gain where auto-exposure has them now (read from the last frame's
    // metadata), set on the next request; released by turning AE back on.
    Status lock_exposure(bool locked) override {
        if (!camera_) return {};
        pending_lock_ = locked ? 1 : 0;
        return {};
    }

private:
    static constexpr std::size_t kMaxRequests = 16;
    struct Map {
        void* data = nullptr;
        std::size_t length = 0;
        unsigned offset = 0;
    };

    void requeue(lc::Request* req) {
        if (!running_) return;
        req->reuse(lc::Request::ReuseBuffers);
        if (pending_lock_ >= 0) {
            // Control lists are only touched on a lock change, never per frame.
            if (pending_lock_ == 1) {
                req->controls().set(lc::controls::AeEnable, false);
                if (last_exposure_us_ > 0) req->controls().set(lc::controls::ExposureTime, last_exposure_us_);
                if (last_gain_ > 0) req->controls().set(lc::controls::AnalogueGain, last_gain_);
            } else {
                req->controls().set(lc::controls::AeEnable, true);
            }
            pending_lock_ = -1;
        }
        camera_->queueRequest(req);
    }

    void on_completed(lc::Request* req) {  // libcamera's thread
        if (req->status() == lc::Request::RequestCancelled) return;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (head_ - tail_ < kMaxRequests) ring_[head_++ % kMaxRequests] = req;
        }
        const uint64_t one = 1;
        (void)!::write(event_.get(), &one, sizeof one);
    }

    void on_disconnected() {
        gone_ = true;
        const uint64_t one = 1;
        (void)!::write(event_.get(), &one, sizeof one);
    }

    void shutdown() {
        stop();
        requests_.clear();
        for (const Map& m : maps_) ::munmap(m.data, m.length);
        maps_.clear();
        allocator_.reset();
        config_.reset();
        if (camera_ && acquired_) camera_->release();
        acquired_ = false;
        camera_.reset();
        if (manager_ && manager_started_) manager_->stop();
        manager_started_ = false;
        manager_.reset();
    }

    LibcameraOptions options_;
    std::unique_ptr<lc::CameraManager> manager_;
    bool manager_started_ = false;
    std::shared_ptr<lc::Camera> camera_;
    bool acquired_ = false;
    std::unique_ptr<lc::CameraConfiguration> config_;
    lc::Stream* stream_ = nullptr;
    std::unique_ptr<lc::FrameBufferAllocator> allocator_;
    std::vector<std::unique_ptr<lc::Request>> requests_;
    std::vector<Map> maps_;
    StreamFormat format_;
    int stride_ = 0;
    bool running_ = false;
    UniqueFd event_;
    std::mutex mutex_;
    std::array<lc::Request*, kMaxRequests> ring_{};
    std::size_t head_ = 0;
    std::size_t tail_ = 0;
    std::atomic<bool> gone_{false};  // set on libcamera's thread
    std::string end_reason_;
    int pending_lock_ = -1;
    int32_t last_exposure_us_ = 0;
    float last_gain_ = 0;
};

}  // namespace

std::unique_ptr<Camera> make_libcamera_camera(const LibcameraOptions& options) {
    return std::make_unique<LibcameraCamera>(options);
}

}  // namespace easecam::hal
