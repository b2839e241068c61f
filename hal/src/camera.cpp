#include "easecam/hal/camera.h"

#include "easecam/hal/clock.h"

namespace easecam::hal {

int64_t Camera::next_due_ns() const { return kNever; }
Status Camera::lock_exposure(bool) { return {}; }

}  // namespace easecam::hal

#include "easecam/hal/libcamera_camera.h"

#if !EASECAM_HAVE_LIBCAMERA
namespace easecam::hal {
std::unique_ptr<Camera> make_libcamera_camera(const LibcameraOptions&) { return nullptr; }
}  // namespace easecam::hal
#endif
