// Soak: easecamd records >= 1000 takes in one run (an accelerated simulation: tiny recorded frames
// played at full speed, a scripted button), while a "host" reads back and deletes takes as they
// come, as an operator pulling and clearing the device would. Memory (VmRSS, VmHWM), open file
// descriptors and the time per take are sampled every 100 takes and must stay flat.
// EASECAM_SOAK_TAKES sets the number of takes (docs/reliability.md has a long run).
#include <dirent.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "faults/fault_support.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::faults;

namespace {

long status_kb(const char* key) {
    std::ifstream status("/proc/self/status");
    std::string k;
    long v = -1;
    while (status >> k) {
        if (k == key) {
            status >> v;
            return v;
        }
        status.ignore(4096, '\n');
    }
    return -1;
}

int open_fds() {
    int n = 0;
    if (DIR* d = ::opendir("/proc/self/fd")) {
        while (const dirent* e = ::readdir(d))
            if (e->d_name[0] != '.') ++n;
        ::closedir(d);
        --n;  // the directory stream itself
    }
    return n;
}

double now_s() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct Sample {
    int takes;
    long rss_kb, hwm_kb;
    int fds;
    double take_ms;  // median wall time per take over the interval
    std::size_t in_store;
};

// After every frame: notices each stored take, and acts as the host does.
class Host final : public firmware::FrameProbe {
public:
    firmware::Daemon* daemon = nullptr;
    int stored = 0, pulled = 0, deleted = 0;
    std::string problems;
    std::vector<Sample> samples;
    std::vector<double> interval;
    double last_store_s = 0;

    void before_frame() override {}
    void after_frame(firmware::State, firmware::State, int32_t) override {
        const store::TakeId last = daemon->status().last_take;
        if (last == seen_) return;
        seen_ = last;
        ++stored;
        const double t = now_s();
        if (last_store_s > 0) interval.push_back((t - last_store_s) * 1000);
        last_store_s = t;
        store::TakeStore* s = daemon->store();
        // The host pulls every take (reads it whole, every checksum) and deletes all but the
        // newest few, as an operator clearing the device after each sync would.
        auto take = s->read(last, store::Verify::kAll);
        if (!take) problems += take.error().message + "\n";
        else ++pulled;
        auto ids = s->list();
        if (ids && ids->size() > 8)
            for (std::size_t i = 0; i + 8 < ids->size(); ++i) {
                if (Status r = s->remove((*ids)[i]); !r) problems += r.error().message + "\n";
                else ++deleted;
            }
        if (stored % 100 == 0) {
            samples.push_back({stored, status_kb("VmRSS:"), status_kb("VmHWM:"), open_fds(), median(interval),
                               s->list() ? s->list()->size() : 0});
            interval.clear();
        }
    }

private:
    store::TakeId seen_ = 0;
};

}  // namespace

TEST_GROUP(Soak){};

TEST(Soak, ThousandTakesWithPullsAndDeletesStayFlat) {
    const char* env = std::getenv("EASECAM_SOAK_TAKES");
    const int takes = std::max(200, env && *env ? std::atoi(env) : 1000);
    test::ScratchDir dir("easecam-soak");
    const std::string y4m = dir / "g.y4m";
    const int file_frames = write_gestures(y4m, 32, 24, 4, 4, 8, 4);  // 64 frames
    CHECK_EQUAL(64, file_frames);
    // A take every 16 frames: pressed, 10 frames recorded, pressed again.
    std::string script;
    for (int i = 0; i < takes; ++i) {
        const int f = 16 * i;
        script += "f" + std::to_string(f) + " press\nf" + std::to_string(f + 1) + " release\nf" +
                  std::to_string(f + 12) + " press\nf" + std::to_string(f + 13) + " release\n";
    }
    test::spit(dir / "soak.btn", script);
    const int loops = (16 * takes + 16) / file_frames + 1;

    Host host;
    firmware::RunOptions run;
    run.sim = true;
    run.probe = &host;
    run.camera_factory = troubled_camera(y4m, {.loops = loops}, std::make_shared<CameraLog>());
    const firmware::Config cfg = sim_config(y4m, dir / "soak.btn", dir / "store", {{"log.level", "error"}});
    const double t0 = now_s();
    int rc = -1;
    {
        auto daemon = firmware::Daemon::create(cfg, run);
        CHECK_TRUE_TEXT(daemon.ok(), daemon.ok() ? "" : daemon.error().message.c_str());
        host.daemon = daemon.value().get();
        rc = daemon.value()->run();
    }
    const double elapsed = now_s() - t0;
    CHECK_EQUAL(0, rc);
    CHECK_TRUE_TEXT(host.problems.empty(), host.problems.c_str());
    CHECK_EQUAL(takes, host.stored);
    CHECK_EQUAL(takes, host.pulled);
    const StoreCheck end = check_store(dir / "store");
    CHECK_TRUE_TEXT(end.ok() && end.ids.size() <= 9, end.problems.c_str());
    CHECK_EQUAL(static_cast<store::TakeId>(takes), end.ids.back());  // every id used once, in order

    std::string table = "\n  takes   VmRSS kB   VmHWM kB   fds   ms/take   in store";
    char line[128];
    for (const Sample& s : host.samples) {
        std::snprintf(line, sizeof line, "\n  %5d   %8ld   %8ld   %3d   %7.2f   %8zu", s.takes, s.rss_kb, s.hwm_kb, s.fds,
                      s.take_ms, s.in_store);
        table += line;
    }
    // Flat: after the first 100 takes (warm-up), memory grows by at most 2 MB, no descriptor is
    // left open, and a take costs no more at the end than at the start (2x: the machine is shared).
    CHECK_TRUE(host.samples.size() >= 2);
    const Sample& first = host.samples.front();
    const Sample& last = host.samples.back();
    CHECK_TRUE_TEXT(last.rss_kb - first.rss_kb <= 2048, table.c_str());
    CHECK_TRUE_TEXT(last.hwm_kb - first.hwm_kb <= 2048, table.c_str());
    for (const Sample& s : host.samples) CHECK_EQUAL_TEXT(first.fds, s.fds, table.c_str());
    CHECK_TRUE_TEXT(last.take_ms <= 2 * host.samples[1].take_ms + 1, table.c_str());
    std::snprintf(line, sizeof line, "%d takes in %.1f s (%.1f ms a take), %d pulled, %d deleted", takes, elapsed,
                  elapsed * 1000 / takes, host.pulled, host.deleted);
    UT_PRINT((std::string("soak: ") + line + "; memory, descriptors and time per take flat:" + table).c_str());
}
