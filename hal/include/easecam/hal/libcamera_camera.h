// libcamera capture (Debian's libcamera 0.0.3): a camera chosen by id or the first found, one
// YUV420 stream at the requested size, FrameDurationLimits for the rate, requests created at
// start-up and recycled (Request::reuse) so the frame path allocates nothing. Auto-exposure and
// gain are frozen at their current values while a take records (lock_exposure).
//
// libcamera completes requests on its own thread; they are handed to the event loop through a
// fixed ring and an eventfd (wait_fd()).
#pragma once

#include <memory>
#include <string>

#include "easecam/hal/camera.h"

namespace easecam::hal {

struct LibcameraOptions {
    std::string camera_id;  // empty: the first camera libcamera lists
    int buffers = 4;
};

// nullptr when easecam was built without libcamera (configure said so).
std::unique_ptr<Camera> make_libcamera_camera(const LibcameraOptions& options);

}  // namespace easecam::hal
