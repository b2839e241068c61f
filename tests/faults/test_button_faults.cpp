// Button trouble: contact bounce, a line stuck pressed, presses while the last take is being
// analysed and stored. Whatever the button does, the takes are exactly the ones meant, and
// nothing stored is touched by a press it should not act on.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "faults/fault_support.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::faults;

namespace {

std::vector<std::string> frames_of(const std::string& store_dir) {
    std::vector<std::string> frames;
    for (store::TakeId id : check_store(store_dir).ids)
        frames.push_back(test::slurp(store_dir + "/takes/" + store::take_dir_name(id) + "/frames.y4m"));
    return frames;
}

bool rejected(const std::string& store_dir, store::TakeId id) {
    auto doc = nlohmann::json::parse(test::slurp(store_dir + "/takes/" + store::take_dir_name(id) + "/analysis.json"));
    return doc["take"]["rejected"].get<bool>();
}

// "T action" followed by `n` bounces `gap_ms` apart.
std::string bouncy(double t, const char* action, int n, double gap_ms) {
    const char* other = std::string(action) == "press" ? "release" : "press";
    std::string s;
    char line[64];
    const double gap = gap_ms / 1000;
    for (int i = 0; i < n; ++i) {
        std::snprintf(line, sizeof line, "%.4f %s\n%.4f %s\n", t + gap * (2 * i), action, t + gap * (2 * i + 1), other);
        s += line;
    }
    std::snprintf(line, sizeof line, "%.4f %s\n", t + gap * (2 * n), action);
    return s + line;
}

// The frames of each take of a store.
std::vector<int32_t> take_lengths(const std::string& store_dir) {
    std::vector<int32_t> n;
    auto s = store::TakeStore::open(store_dir, {.read_only = true});
    for (store::TakeId id : check_store(store_dir).ids) n.push_back(s->read(id, store::Verify::kAll)->meta.frames);
    return n;
}

}  // namespace

TEST_GROUP(ButtonFaults) {
    std::unique_ptr<test::ScratchDir> dir;
    std::string y4m;
    void setup() override {
        dir = std::make_unique<test::ScratchDir>("easecam-button");
        y4m = *dir / "g.y4m";
        CHECK_EQUAL(96, write_gestures(y4m, 64, 48, 3));
    }
    void teardown() override { dir.reset(); }
};

// Every edge bounces. Contact bounce (up to 6 bounces 1 ms apart) gives the same takes as a clean
// button, frame for frame; long chatter (up to 6 bounces 3 ms apart, confirmed a frame later)
// still gives exactly the takes meant, each within a frame of the clean one at either end.
TEST(ButtonFaults, BounceGivesExactlyTheTakesOfACleanButton) {
    const std::pair<double, const char*> edges[] = {{0.100, "press"}, {0.200, "release"}, {1.000, "press"},
                                                    {1.100, "release"}, {1.500, "press"}, {1.600, "release"},
                                                    {2.400, "press"}, {2.500, "release"}};
    std::string clean_script, bounce, chatter;
    int n = 0;
    for (auto [t, a] : edges) {
        char line[32];
        std::snprintf(line, sizeof line, "%.3f %s\n", t, a);
        clean_script += line;
        bounce += bouncy(t, a, n % 6 + 1, 1.0);
        chatter += bouncy(t, a, n % 6 + 1, 3.0);
        ++n;
    }
    test::spit(*dir / "clean.btn", clean_script);
    test::spit(*dir / "bounce.btn", bounce);
    test::spit(*dir / "chatter.btn", chatter);
    const DaemonRun clean = run_daemon(sim_config(y4m, *dir / "clean.btn", *dir / "clean", {{"log.level", "info"}}));
    const DaemonRun b = run_daemon(sim_config(y4m, *dir / "bounce.btn", *dir / "bounce", {{"log.level", "info"}}));
    const DaemonRun c = run_daemon(sim_config(y4m, *dir / "chatter.btn", *dir / "chatter", {{"log.level", "info"}}));
    CHECK_EQUAL(0, clean.exit_code);
    CHECK_EQUAL_TEXT(0, b.exit_code, b.log.c_str());
    CHECK_EQUAL_TEXT(0, c.exit_code, c.log.c_str());
    const auto want = frames_of(*dir / "clean");
    CHECK_EQUAL(2u, want.size());
    CHECK_TRUE_TEXT(frames_of(*dir / "bounce") == want, (clean.log + "\n----\n" + b.log).c_str());
    const auto clean_n = take_lengths(*dir / "clean");
    const auto chatter_n = take_lengths(*dir / "chatter");
    CHECK_EQUAL_TEXT(clean_n.size(), chatter_n.size(), c.log.c_str());
    for (std::size_t i = 0; i < clean_n.size() && i < chatter_n.size(); ++i)
        CHECK_TRUE_TEXT(std::abs(clean_n[i] - chatter_n[i]) <= 2, c.log.c_str());
    const auto count = [](const std::string& s) { return std::count(s.begin(), s.end(), '\n'); };
    UT_PRINT(("bounce: " + std::to_string(count(bounce)) + " raw edges for 8 presses and releases gave the same 2 "
              "takes as a clean button, frame for frame; chatter (" + std::to_string(count(chatter)) +
              " edges over up to 36 ms) the same 2 takes within a frame")
                 .c_str());
}

// Stuck pressed: held after stopping a take, the press was spent and does nothing (no reject, no
// new take) until it is let go; stuck while idle it rejects the last take once and no more.
TEST(ButtonFaults, StuckPressedLineDoesNothingMore) {
    test::spit(*dir / "s.btn",
               "f0 press\nf1 release\n"  // take 1
               "f20 press\n"             // stops take 1 ... and stays down 2.5 s
               "f95 release\n"
               "f100 press\nf101 release\nf120 press\nf121 release\n"  // take 2: the button works again
               "f130 press\n");          // stuck while idle, for the rest of the run
    firmware::RunOptions run;  // the file played three times over: 288 frames
    run.camera_factory = troubled_camera(y4m, {.loops = 3}, std::make_shared<CameraLog>());
    const DaemonRun r = run_daemon(sim_config(y4m, *dir / "s.btn", *dir / "store", {{"log.level", "info"}}), run);
    CHECK_EQUAL_TEXT(0, r.exit_code, r.log.c_str());
    const StoreCheck after = check_store(*dir / "store");
    CHECK_TRUE_TEXT(after.ok() && after.ids.size() == 2, (after.problems + r.log).c_str());
    CHECK_FALSE(rejected(*dir / "store", 1));  // the long hold after stopping it did not reject it
    CHECK_TRUE(rejected(*dir / "store", 2));   // the stuck line while idle rejected the last take, once
    CHECK_TRUE_TEXT(r.logged("take 2: marked rejected") && !r.logged("take 1: marked rejected"), r.log.c_str());
    CHECK_EQUAL_TEXT(r.log.find("marked rejected"), r.log.rfind("marked rejected"), r.log.c_str());  // once
    UT_PRINT("stuck button: a hold after stopping a take did nothing; stuck while idle it rejected the last take "
             "once; 2 takes, both verified");
}

// Presses while the last take is analysed and stored (slow storage: every fsync takes 300 ms)
// are ignored, and the button works as soon as the take is stored. Real time.
TEST(ButtonFaults, PressesDuringAnalysisAreIgnored) {
    CHECK_EQUAL(128, write_gestures(y4m, 64, 48, 4));  // 4.3 s
    test::spit(*dir / "s.btn",
               "0.10 press\n0.20 release\n1.00 press\n1.10 release\n"  // take 1, stored slowly
               "1.30 press\n1.40 release\n1.60 press\n1.70 release\n"  // while it is analysed and stored
               "2.80 press\n2.90 release\n3.80 press\n3.90 release\n");  // take 2
    int slowed = 0;
    DaemonRun r;
    {
        ScopedInjector slow([&](io_fault::Op op, const char*) {
            if (op == io_fault::Op::kSync || op == io_fault::Op::kSyncDir) {
                ++slowed;
                usleep(120000);
            }
            return 0;
        });
        r = run_daemon(
            sim_config(y4m, *dir / "s.btn", *dir / "store", {{"camera.realtime", "true"}, {"log.level", "info"}}));
    }
    CHECK_EQUAL_TEXT(0, r.exit_code, r.log.c_str());
    const StoreCheck after = check_store(*dir / "store");
    CHECK_TRUE_TEXT(after.ok() && after.ids.size() == 2, (after.problems + r.log).c_str());
    std::size_t busy = 0;
    for (std::size_t at = r.log.find("busy analysing"); at != std::string::npos; at = r.log.find("busy analysing", at + 1))
        ++busy;
    CHECK_EQUAL_TEXT(2u, busy, r.log.c_str());
    UT_PRINT(("presses during analysis: 2 presses while take 1 was analysed and stored (" + std::to_string(slowed) +
              " slowed fsyncs) were ignored, then take 2 was recorded; 2 takes, both verified")
                 .c_str());
}
