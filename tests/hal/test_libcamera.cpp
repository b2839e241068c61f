// The libcamera backend is built against Debian's libcamera; with no camera on this machine it
// must fail cleanly at open(). With a camera attached the test says so and stops.
#include <string>

#include "easecam/hal/libcamera_camera.h"

#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

using namespace easecam::hal;

// libcamera registers its log categories and IPA manager once per process and never frees
// them: not ours to count as leaks.
TEST_GROUP(Libcamera) {
    void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
    void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(Libcamera, OpenWithoutACameraIsAnError) {
#if EASECAM_HAVE_LIBCAMERA
    auto cam = make_libcamera_camera({"easecam-no-such-camera", 4});
    CHECK(cam != nullptr);
    auto f = cam->open({160, 120, 30, 1});
    CHECK_FALSE(f.ok());
    CHECK(f.error().message.find("easecam-no-such-camera") != std::string::npos);
#else
    UT_PRINT("SKIPPED: built without libcamera (libcamera-dev missing)");
    CHECK(make_libcamera_camera({}) == nullptr);
#endif
}
