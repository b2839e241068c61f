// Full and failing storage. Write errors (EIO) and a full disk (ENOSPC) injected at each kind of
// durable-write step of a take through the store's io_fault seam, and a real size-limited tmpfs
// filled up before and during a take (needs root: skipped loudly otherwise). Each time the take
// is refused or ended with a clear error naming the file, nothing stored earlier is lost, and
// the device records again once the cause has gone.
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "faults/fault_support.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::faults;
namespace fs = std::filesystem;

namespace {

// Take 1; take 2 (meets the fault); a pause long enough for the device's own retry (2 s) to
// find the cause gone; take 3. Without a fault the same script gives three takes.
constexpr const char* kScript =
    "f0 press\nf1 release\nf20 press\nf21 release\n"
    "f24 press\nf25 release\nf44 press\nf45 release\n"
    "f110 press\nf111 release\nf126 press\nf127 release\n";

struct Fault {
    const char* what;                                  // for the report
    std::function<bool(io_fault::Op, const std::string&)> hits;  // the step that fails (take 2's)
    int error;                                         // errno
    const char* message;                               // what the log must say
    bool take2_may_survive;                            // the fault comes after take 2's commit point
};

bool is(io_fault::Op a, io_fault::Op b) { return a == b; }

// The frames of each take of a store, in id order.
std::vector<std::string> frames_of(const std::string& store_dir, const std::vector<store::TakeId>& ids) {
    std::vector<std::string> frames;
    for (store::TakeId id : ids)
        frames.push_back(test::slurp(store_dir + "/takes/" + store::take_dir_name(id) + "/frames.y4m"));
    return frames;
}

}  // namespace

TEST_GROUP(StorageFaults) {
    std::unique_ptr<test::ScratchDir> dir;
    std::string mounted;  // unmounted here: a failed check leaves the test without unwinding
    void setup() override { dir = std::make_unique<test::ScratchDir>("easecam-storage"); }
    void teardown() override {
        if (!mounted.empty()) ::umount2(mounted.c_str(), MNT_DETACH);
        dir.reset();
    }
};

TEST(StorageFaults, WriteErrorsAtEveryStepOfATake) {
    const std::string y4m = *dir / "g.y4m";
    CHECK_EQUAL(128, write_gestures(y4m, 64, 48, 4));
    test::spit(*dir / "s.btn", kScript);
    // The session undisturbed: its three takes' frames.
    const auto clean = run_daemon(sim_config(y4m, *dir / "s.btn", *dir / "clean", {{"log.level", "info"}}));
    CHECK_EQUAL_TEXT(0, clean.exit_code, clean.log.c_str());
    const auto want = frames_of(*dir / "clean", check_store(*dir / "clean").ids);
    CHECK_EQUAL(3u, want.size());

    using Op = io_fault::Op;
    const std::string t2 = "take-000002";
    const Fault faults[] = {
        {"next-id write as take 2 starts", [&](Op op, const std::string& p) { return is(op, Op::kWrite) && ends_with(p, "/next-id.tmp"); }, EIO, "Input/output error", false},
        {"take 2's folder created", [&](Op op, const std::string& p) { return is(op, Op::kMkdir) && contains(p, t2); }, EIO, "cannot create directory", false},
        {"frames.y4m created", [&](Op op, const std::string& p) { return is(op, Op::kCreate) && contains(p, t2 + ".partial/frames.y4m"); }, EIO, "frames.y4m", false},
        {"a frame written mid-take (EIO)", [n = 0, &t2](Op op, const std::string& p) mutable { return is(op, Op::kWrite) && contains(p, t2 + ".partial/frames.y4m") && ++n == 8; }, EIO, "Input/output error", false},
        {"a frame written mid-take (disk full)", [n = 0, &t2](Op op, const std::string& p) mutable { return is(op, Op::kWrite) && contains(p, t2 + ".partial/frames.y4m") && ++n == 8; }, ENOSPC, "No space left on device", false},
        {"frames.y4m fsynced after the take", [&](Op op, const std::string& p) { return is(op, Op::kSync) && contains(p, t2 + ".partial/frames.y4m"); }, EIO, "cannot sync", false},
        {"analysis.json written", [&](Op op, const std::string& p) { return is(op, Op::kWrite) && contains(p, t2 + ".partial/analysis.json"); }, ENOSPC, "analysis.json", false},
        {"MANIFEST written", [&](Op op, const std::string& p) { return is(op, Op::kWrite) && contains(p, t2 + ".partial/MANIFEST"); }, EIO, "MANIFEST", false},
        {"MANIFEST fsynced", [&](Op op, const std::string& p) { return is(op, Op::kSync) && contains(p, t2 + ".partial/MANIFEST"); }, EIO, "cannot sync", false},
        {"the commit rename", [&](Op op, const std::string& p) { return is(op, Op::kRename) && ends_with(p, "/takes/" + t2); }, EIO, "cannot commit take", false},
        {"takes/ fsynced after the commit", [renamed = false, &t2](Op op, const std::string& p) mutable {
             renamed = renamed || (is(op, Op::kRename) && ends_with(p, "/takes/" + t2));
             return renamed && is(op, Op::kSyncDir) && ends_with(p, "/takes"); }, EIO, "cannot sync directory", true},
    };
    int tried = 0;
    std::string report;
    for (const Fault& fault : faults) {
        const std::string store_dir = *dir / ("store-" + std::to_string(tried));
        int injected = 0;
        DaemonRun run;
        {
            bool armed = false;  // from take 1's commit on: the fault is take 2's
            ScopedInjector inject([&](io_fault::Op op, const char* path) {
                if (!armed) {
                    armed = op == io_fault::Op::kRename && ends_with(path, "/takes/take-000001");
                    return 0;
                }
                if (injected == 0 && fault.hits(op, path)) {
                    ++injected;
                    return fault.error;
                }
                return 0;
            });
            run = run_daemon(sim_config(y4m, *dir / "s.btn", store_dir, {{"log.level", "info"}}));
        }
        const std::string what = std::string(fault.what) + ": ";
        CHECK_EQUAL_TEXT(1, injected, (what + "the fault was never reached").c_str());
        CHECK_EQUAL_TEXT(0, run.exit_code, (what + run.start_error + "\n" + run.log).c_str());
        CHECK_TRUE_TEXT(run.logged("state: error (storage)") && run.logged(fault.message), (what + run.log).c_str());
        const StoreCheck after = check_store(store_dir);
        CHECK_TRUE_TEXT(after.ok(), (what + after.problems).c_str());
        // Take 1 (stored earlier) and take 3 (after the fault went) are there, verified and
        // byte-identical to the undisturbed session's; take 2 only if the fault came after its
        // commit point.
        const auto got = frames_of(store_dir, after.ids);
        const bool has2 = std::find(got.begin(), got.end(), want[1]) != got.end();
        CHECK_TRUE_TEXT(got.size() == (has2 ? 3u : 2u) && got.front() == want[0] && got.back() == want[2],
                        (what + std::to_string(got.size()) + " takes\n" + run.log).c_str());
        CHECK_TRUE_TEXT(!has2 || fault.take2_may_survive, (what + "take 2 stored although its write failed").c_str());
        report += std::string("\n  ") + fault.what + " (" + std::strerror(fault.error) + "): take 2 " +
                  (has2 ? "stored (the error came after its commit point)" : "refused/ended") + ", takes 1 and 3 verified";
        ++tried;
    }
    UT_PRINT(("storage faults injected: " + std::to_string(tried) + ", every time the take was refused or ended "
              "with a clear error, takes stored earlier intact, the next take stored:" + report)
                 .c_str());
}

// A real small filesystem, filled before a take and during one.
TEST(StorageFaults, FullTmpfsBeforeAndDuringATake) {
    const std::string mnt = *dir / "mnt";
    fs::create_directories(mnt);
    if (::mount("tmpfs", mnt.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, "size=3m,mode=0755") != 0) {
        UT_PRINT(("SKIPPED: cannot mount a size-limited tmpfs here (" + std::string(std::strerror(errno)) +
                  "; needs root with CAP_SYS_ADMIN). The injected ENOSPC cases of WriteErrorsAtEveryStepOfATake "
                  "still ran.").c_str());
        return;
    }
    mounted = mnt;
    const std::string y4m = *dir / "g.y4m";
    CHECK_EQUAL(128, write_gestures(y4m, 64, 48, 4));
    test::spit(*dir / "s.btn", kScript);
    const std::string store_dir = mnt + "/store";
    const std::string fill = mnt + "/fill";
    // Fills the filesystem up to `leave` bytes of free space.
    const auto fill_up = [&](uint64_t leave) {
        const auto space = fs::space(mnt);
        const uint64_t n = space.available > leave ? space.available - leave : 0;
        FILE* f = std::fopen(fill.c_str(), "ab");
        std::vector<char> block(4096, 'x');
        for (uint64_t done = 0; f && done < n; done += block.size())
            if (std::fwrite(block.data(), 1, std::min<uint64_t>(block.size(), n - done), f) == 0) break;
        if (f) std::fclose(f);
    };
    const auto cfg = sim_config(y4m, *dir / "s.btn", store_dir, {{"take.max_seconds", "1"}, {"log.level", "info"}});

    // The session undisturbed, for its takes' frames.
    const auto clean = run_daemon(sim_config(y4m, *dir / "s.btn", *dir / "clean", {{"take.max_seconds", "1"}}));
    CHECK_EQUAL_TEXT(0, clean.exit_code, clean.log.c_str());
    const auto want = frames_of(*dir / "clean", check_store(*dir / "clean").ids);
    CHECK_EQUAL(3u, want.size());

    struct Case {
        const char* what;
        int64_t fill_at, free_at;  // camera frames
        const char* message;
    };
    // Before take 2 starts (frame 25), and while it records.
    const Case cases[] = {{"filled before a take", 22, 47, "storage full"},
                          {"filled during a take", 32, 47, "No space left on device"}};
    std::string report;
    for (const Case& c : cases) {
        fs::remove_all(store_dir);
        FrameActions actions;
        actions.at(c.fill_at, [&] { fill_up(0); });
        actions.at(c.free_at, [&] { fs::remove(fill); });
        firmware::RunOptions run;
        run.probe = &actions;
        const DaemonRun r = run_daemon(cfg, run);
        const std::string what = std::string(c.what) + ": ";
        CHECK_EQUAL_TEXT(0, r.exit_code, (what + r.log).c_str());
        CHECK_TRUE_TEXT(r.logged("state: error (storage)") && r.logged(c.message), (what + r.log).c_str());
        const StoreCheck after = check_store(store_dir);
        CHECK_TRUE_TEXT(after.ok(), (what + after.problems).c_str());
        const auto got = frames_of(store_dir, after.ids);
        CHECK_TRUE_TEXT(got.size() == 2 && got.front() == want[0] && got.back() == want[2], (what + r.log).c_str());
        report += std::string("\n  ") + c.what + ": take 2 refused or ended (\"" + c.message +
                  "\"), take 1 intact, take 3 stored once the space came back";
    }
    UT_PRINT(("a real 3 MB tmpfs, full:" + report).c_str());
}
