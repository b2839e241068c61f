// Camera trouble: dropped frames, stalls, a frame of the wrong size and a device that vanishes
// mid-take (and stays away for a while). The take records the drops and the real time it took,
// or ends cleanly with the frames it has; the firmware goes back to idle, retrying the camera
// until it is back, and records again.
#include <algorithm>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "easecam/common/y4m.h"
#include "faults/fault_support.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::faults;

namespace {

constexpr const char* kTwoTakes =
    "f0 press\nf1 release\nf40 press\nf41 release\n"
    "8.00 press\n8.10 release\n9.00 press\n9.10 release\n";

store::StoredTake read_take(const std::string& store_dir, store::TakeId id) {
    auto s = store::TakeStore::open(store_dir, {.read_only = true});
    CHECK_TRUE(s.ok());
    auto t = s->read(id, store::Verify::kAll);
    CHECK_TRUE_TEXT(t.ok(), t.ok() ? "" : t.error().message.c_str());
    return std::move(t.value());
}

}  // namespace

TEST_GROUP(CameraFaults) {
    std::unique_ptr<test::ScratchDir> dir;
    std::string y4m;
    void setup() override {
        dir = std::make_unique<test::ScratchDir>("easecam-camera");
        y4m = *dir / "g.y4m";
        CHECK_EQUAL(96, write_gestures(y4m, 64, 48, 3));
    }
    void teardown() override { dir.reset(); }
};

// Drops early in a take, single and in runs, and stalls: every drop is in the take's metadata
// where it happened, and the recording time counts the stalls. (A frame lost before the take's
// first frame is not the take's: the take starts with the first frame that arrives.)
TEST(CameraFaults, DropsAndStallsAreRecorded) {
    test::spit(*dir / "s.btn", "f0 press\nf1 release\nf60 press\nf61 release\n");
    // The take runs from frame 2 to the stop press at 2.0 s of the recording's timeline: frames
    // that arrive later because of a stall are not in it, and its recording time is real time.
    struct Case {
        const char* drop;
        const char* stall;
        int32_t drops;
        std::size_t events;
        int32_t frames;        // stored
        int64_t recording_ms;  // first to last stored frame
    };
    const Case cases[] = {
        {"3", "", 1, 1, 58, 1933},                 // the take's second frame
        {"10,11,12", "", 3, 1, 56, 1933},          // a run
        {"5,9,30,31,50", "", 5, 4, 54, 1933},      // scattered
        {"", "20:500", 0, 0, 44, 1933},            // a half-second stall: 15 frames fewer in 2 s
        {"15,16", "25:250,40:1000", 2, 1, 36, 1483},
    };
    int tried = 0;
    for (const Case& c : cases) {
        const std::string store_dir = *dir / ("store-" + std::to_string(tried++));
        std::vector<std::pair<std::string, std::string>> extra;
        if (*c.drop) extra.emplace_back("camera.drop", c.drop);
        if (*c.stall) extra.emplace_back("camera.stall", c.stall);
        extra.emplace_back("log.level", "info");
        const DaemonRun r = run_daemon(sim_config(y4m, *dir / "s.btn", store_dir, extra));
        const std::string what = std::string("drop ") + c.drop + " stall " + c.stall + "\n" + r.log;
        CHECK_EQUAL_TEXT(0, r.exit_code, what.c_str());
        const store::StoredTake t = read_take(store_dir, 1);
        CHECK_EQUAL_TEXT(c.drops, t.meta.drops, what.c_str());
        CHECK_EQUAL_TEXT(c.events, t.meta.drop_events.size(), what.c_str());
        int32_t sum = 0;
        for (const auto& e : t.meta.drop_events) sum += e.count;
        CHECK_EQUAL(c.drops, sum);
        CHECK_EQUAL_TEXT(c.frames, t.meta.frames, what.c_str());
        CHECK_TRUE_TEXT(std::abs(t.meta.recording_ms - c.recording_ms) <= 1, (std::to_string(t.meta.recording_ms) + " ms\n" + what).c_str());
        if (c.drops > 0) CHECK_TRUE(r.logged("camera lost"));
    }
    UT_PRINT(("camera drops and stalls: " + std::to_string(tried) + " cases, every drop counted where it "
              "happened, stalls in the recording time, every take stored and verified")
                 .c_str());
}

// A frame of another size arrives mid-take: the take ends with the frames before it and is
// stored; the camera is opened again and the next take is recorded.
TEST(CameraFaults, WrongSizeFrameEndsTheTakeCleanly) {
    test::spit(*dir / "s.btn", kTwoTakes);
    auto log = std::make_shared<CameraLog>();
    firmware::RunOptions run;
    run.camera_factory = troubled_camera(y4m, {.wrong_size_at = 20, .loops = 4}, log);
    const DaemonRun r = run_daemon(sim_config(y4m, *dir / "s.btn", *dir / "store", {{"log.level", "info"}}), run);
    CHECK_EQUAL_TEXT(0, r.exit_code, r.log.c_str());
    CHECK_TRUE_TEXT(r.logged("a 62x48 frame arrived in a 64x48 stream"), r.log.c_str());
    const StoreCheck after = check_store(*dir / "store");
    CHECK_TRUE_TEXT(after.ok() && after.ids.size() == 2, (after.problems + r.log).c_str());
    const store::StoredTake first = read_take(*dir / "store", 1);
    STRCMP_EQUAL("camera_lost", first.meta.stop_reason.c_str());
    CHECK_EQUAL(18, first.meta.frames);  // frames 2..19
    CHECK_EQUAL(2, log->opens);          // opened again after the bad frame
    STRCMP_EQUAL("button", read_take(*dir / "store", 2).meta.stop_reason.c_str());
    UT_PRINT("wrong-size frame: the take ended with its 18 good frames, stored and verified; camera reopened; "
             "the next take stored");
}

// The device vanishes mid-take and fails to come back twice: the take is kept (camera_lost), the
// firmware shows the camera error, retries on its own, and records once the camera is back.
TEST(CameraFaults, VanishedCameraIsRetriedUntilItIsBack) {
    test::spit(*dir / "s.btn", kTwoTakes);
    auto log = std::make_shared<CameraLog>();
    firmware::RunOptions run;
    run.camera_factory = troubled_camera(y4m, {.vanish_at = 25, .fail_opens = 2, .loops = 4}, log);
    const DaemonRun r = run_daemon(sim_config(y4m, *dir / "s.btn", *dir / "store", {{"log.level", "info"}}), run);
    CHECK_EQUAL_TEXT(0, r.exit_code, r.log.c_str());
    CHECK_TRUE_TEXT(r.logged("state: error (camera)") && r.logged("device vanished"), r.log.c_str());
    const StoreCheck after = check_store(*dir / "store");
    CHECK_TRUE_TEXT(after.ok() && after.ids.size() == 2, (after.problems + r.log).c_str());
    const store::StoredTake first = read_take(*dir / "store", 1);
    STRCMP_EQUAL("camera_lost", first.meta.stop_reason.c_str());
    CHECK_EQUAL(23, first.meta.frames);  // frames 2..24
    CHECK_EQUAL(4, log->opens);          // the first, two that failed, the one that worked
    CHECK_EQUAL(2, log->failed_opens);
    STRCMP_EQUAL("button", read_take(*dir / "store", 2).meta.stop_reason.c_str());
    UT_PRINT(("camera vanished mid-take: the take kept its 23 frames (stored, verified, stop reason camera_lost), "
              "camera error shown, " + std::to_string(log->opens - 1) + " reopen attempts (" +
              std::to_string(log->failed_opens) + " failed), the next take stored")
                 .c_str());
}

// A press while the camera is in error tries it at once; once it is back the device records
// (the press must not leave the firmware idle with a camera it still believes lost).
TEST(CameraFaults, PressRecoversTheCamera) {
    test::spit(*dir / "s.btn",
               "f0 press\nf1 release\n"      // take 1 starts
               "1.20 press\n1.30 release\n"  // camera gone since frame 25 (0.83 s): try it now
               "1.50 press\n1.60 release\n"  // take 2 starts
               "2.50 press\n2.60 release\n");
    auto log = std::make_shared<CameraLog>();
    firmware::RunOptions run;
    run.camera_factory = troubled_camera(y4m, {.vanish_at = 25, .loops = 4}, log);
    const DaemonRun r = run_daemon(sim_config(y4m, *dir / "s.btn", *dir / "store", {{"log.level", "info"}}), run);
    CHECK_EQUAL_TEXT(0, r.exit_code, r.log.c_str());
    const StoreCheck after = check_store(*dir / "store");
    CHECK_TRUE_TEXT(after.ok() && after.ids.size() == 2, (after.problems + r.log).c_str());
    CHECK_FALSE_TEXT(r.logged("the camera is not available"), r.log.c_str());
    CHECK_EQUAL(2, log->opens);
    UT_PRINT("camera back after a press in the error state: the next take stored");
}
