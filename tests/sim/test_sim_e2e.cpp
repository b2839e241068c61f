// Hardware-in-the-loop simulation: the real `easecamd --sim` on a recorded gesture, a button
// script and a pseudo-terminal, and the real `easecam extract` / `easecam show` on what it
// stored. Also SIGKILL at random moments: the store never holds a broken take.
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/common/take_store.h"
#include "easecam/common/y4m.h"
#include "support/scratch_dir.h"
#include "support/subprocess.h"
#include "support/gesture_y4m.h"
#include "support/synth.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using easecam::test::ProcessResult;
using easecam::test::run_process;
using easecam::test::ScratchDir;
using easecam::test::slurp;
using easecam::test::spit;
using nlohmann::json;

namespace {

// Writes a synthetic gesture (rest, ease-in-out move, rest) as a mono Y4M.
synth::Gesture write_gesture(const std::string& path, int width = 160, int height = 120, int rest_before = 20,
                             int move = 45, int rest_after = 20) {
    synth::GestureSpec spec;
    spec.width = width;
    spec.height = height;
    spec.dx = width * 0.375;
    spec.rest_before = rest_before;
    spec.move_frames = move;
    spec.rest_after = rest_after;
    synth::Gesture g = synth::render_gesture(spec);
    CHECK(synth::write_gesture_y4m(path, g).ok());
    return g;
}

ProcessResult easecamd(const std::vector<std::string>& args) {
    std::vector<std::string> argv{EASECAMD};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_process(argv);
}

std::string describe(const ProcessResult& r) {
    return "exit " + std::to_string(r.exit_code) + " signal " + std::to_string(r.signal) + "\nstderr:\n" + r.err;
}

bool has(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

std::vector<store::TakeId> takes_in(const std::string& root) {
    store::StoreOptions ro;
    ro.read_only = true;
    auto s = store::TakeStore::open(root, ro);
    if (!s) return {};
    auto ids = s->list();
    return ids ? ids.value() : std::vector<store::TakeId>{};
}

}  // namespace

TEST_GROUP(Simulation) {
    std::unique_ptr<ScratchDir> dir;
    void setup() override { dir = std::make_unique<ScratchDir>("easecam-sim"); }
    void teardown() override { dir.reset(); }
};

TEST(Simulation, TwoPressTakeIsStoredVerifiedAndMatchesExtract) {
    const std::string y4m = *dir / "gesture.y4m";
    write_gesture(y4m);  // 85 frames
    spit(*dir / "take.btn",
         "# one take: start at the first frame, stop after the gesture\n"
         "f0 press\n"
         "f1 release\n"
         "2.70 press   # frame 81\n"
         "2.80 release\n");
    const std::string store_dir = *dir / "store";
    const std::string link = *dir / "easecam-link";
    auto r = easecamd({"--sim", "--frames", y4m, "--button", *dir / "take.btn", "--link", link, "--store", store_dir});
    CHECK_TRUE_TEXT(r.exit_code == 0, describe(r).c_str());
    CHECK_TRUE_TEXT(has(r.err, "link: pseudo-terminal /dev/pts/"), r.err.c_str());
    CHECK_TRUE_TEXT(has(r.err, "symlink " + link), r.err.c_str());
    CHECK_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)));  // removed on exit

    const auto ids = takes_in(store_dir);
    CHECK_EQUAL(1u, ids.size());
    auto take = store::read_take_dir(store_dir + "/takes/take-000001", store::Verify::kAll);
    CHECK_TRUE_TEXT(take.ok(), take.ok() ? "" : take.error().message.c_str());
    const store::TakeMeta& m = take->meta;
    STRCMP_EQUAL("button", m.stop_reason.c_str());
    CHECK_EQUAL(0, m.drops);
    CHECK_FALSE(m.rejected);
    CHECK(has(m.camera, "gesture.y4m"));
    STRCMP_EQUAL("recorded", m.config["camera.backend"].get<std::string>().c_str());

    // The take holds frames 2..81 of the recording, byte for byte (the debounced release at f1
    // starts it before frame 2; the press at frame 81's time stops it after frame 81).
    CHECK_EQUAL(80, m.frames);
    auto whole = media::Y4mReader::open(y4m);
    auto stored = media::Y4mReader::open(take->file_path(store::kFramesFile));
    std::vector<uint8_t> a(160 * 120), b(160 * 120);
    CHECK(whole->seek(2).ok());
    for (int f = 0; f < m.frames; ++f) {
        CHECK(whole->read_frame(a).value());
        CHECK(stored->read_frame(b).value());
        CHECK_TRUE_TEXT(a == b, ("stored frame " + std::to_string(f) + " differs").c_str());
    }

    // Bit-identical to `easecam extract --json` on the same frames.
    auto ex = run_process({EASECAM, "extract", "--json", take->file_path(store::kFramesFile)});
    CHECK_TRUE_TEXT(ex.exit_code == 0, describe(ex).c_str());
    json extracted = json::parse(ex.out);
    json device = take->document;
    device.erase("take");
    CHECK_TRUE(device["speed"] == extracted["speed"]);
    CHECK_TRUE(device["timing"] == extracted["timing"]);
    CHECK_TRUE(device == extracted);  // every key: marker, offset, segment, gestures, window ...
    CHECK_TRUE(device["segment"].is_object());
    CHECK(device["timing"].size() > 30);

    // `easecam show --json` is the same document, metadata included.
    auto show = run_process({EASECAM, "show", "--json", store_dir + "/takes/take-000001"});
    CHECK_TRUE_TEXT(show.exit_code == 0, describe(show).c_str());
    CHECK_TRUE(json::parse(show.out) == take->document);
    auto human = run_process({EASECAM, "show", store_dir + "/takes/take-000001"});
    CHECK_EQUAL(0, human.exit_code);
    CHECK(has(human.out, "checksums verified"));
}

TEST(Simulation, LongPressRejectsTheLastTakeAndCorruptionIsReported) {
    const std::string y4m = *dir / "g.y4m";
    write_gesture(y4m, 80, 60, 10, 20, 10);  // 40 frames
    spit(*dir / "s.btn",
         "f0 press\nf1 release\n"   // take 1
         "f20 press\nf21 release\n"
         "f25 press\nf26 release\n"  // take 2
         "f38 press\nf39 release\n"
         "f45 press\n"                // after the recording: a 2 s hold
         "f105 release\n");
    const std::string store_dir = *dir / "store";
    auto r = easecamd({"--sim", "--frames", y4m, "--button", *dir / "s.btn", "--store", store_dir});
    CHECK_TRUE_TEXT(r.exit_code == 0, describe(r).c_str());
    CHECK(has(r.err, "take 2: marked rejected"));
    const auto ids = takes_in(store_dir);
    CHECK_EQUAL(2u, ids.size());
    auto t1 = store::read_take_dir(store_dir + "/takes/take-000001", store::Verify::kAll);
    auto t2 = store::read_take_dir(store_dir + "/takes/take-000002", store::Verify::kAll);
    CHECK(t1.ok() && t2.ok());
    CHECK_FALSE(t1->meta.rejected);
    CHECK_TRUE(t2->meta.rejected);
    CHECK_EQUAL(19, t1->meta.frames);  // frames 2..20: a press at frame N stops the take after frame N

    // A flipped byte in the stored frames: show fails and names the file.
    std::string bytes = slurp(store_dir + "/takes/take-000001/frames.y4m");
    bytes[bytes.size() / 2] ^= 0x10;
    spit(store_dir + "/takes/take-000001/frames.y4m", bytes);
    auto show = run_process({EASECAM, "show", store_dir + "/takes/take-000001"});
    CHECK_EQUAL(1, show.exit_code);
    CHECK(has(show.err, "frames.y4m: checksum mismatch"));
}

TEST(Simulation, DropsAreRecordedAndStorageFullRefusesTheTake) {
    const std::string y4m = *dir / "g.y4m";
    write_gesture(y4m, 80, 60, 10, 20, 10);
    spit(*dir / "s.btn", "f0 press\nf1 release\nf35 press\nf36 release\n");
    auto r = easecamd({"--sim", "--frames", y4m, "--button", *dir / "s.btn", "--store", *dir / "a", "--drop", "10,11,12"});
    CHECK_TRUE_TEXT(r.exit_code == 0, describe(r).c_str());
    auto t = store::read_take_dir(*dir / "a/takes/take-000001", store::Verify::kAll);
    CHECK(t.ok());
    CHECK_EQUAL(3, t->meta.drops);
    CHECK_EQUAL(1u, t->meta.drop_events.size());
    CHECK_EQUAL(8, t->meta.drop_events[0].before_frame);  // the take starts at frame 2
    CHECK(has(r.err, "camera lost 3 frames"));

    // A 1 MiB budget cannot hold 30 s of frames: the take is refused, the device says why,
    // and nothing is written.
    auto full = easecamd({"--sim", "--frames", y4m, "--button", *dir / "s.btn", "--store", *dir / "b", "--set",
                          "store.budget_mb=1"});
    CHECK_EQUAL(1, full.exit_code);
    CHECK_TRUE_TEXT(has(full.err, "storage full"), full.err.c_str());
    CHECK_EQUAL(0u, takes_in(*dir / "b").size());
}

TEST(Simulation, BadConfigurationIsRefusedWithFileAndLine) {
    spit(*dir / "bad.conf", "[camera]\nbackend = recorded\nframes = x.y4m\nexposure = 3\n");
    auto r = easecamd({"--config", *dir / "bad.conf"});
    CHECK_EQUAL(2, r.exit_code);
    CHECK_TRUE_TEXT(has(r.err, *dir / "bad.conf" + ":4: unknown key 'exposure' in [camera]"), r.err.c_str());
    auto s = easecamd({"--sim", "--frames", *dir / "none.y4m", "--store", *dir / "st"});
    CHECK_EQUAL(1, s.exit_code);
    CHECK(has(s.err, "none.y4m"));
    spit(*dir / "bad.btn", "f0 press\nf2 wiggle\n");
    auto b = easecamd({"--sim", "--frames", *dir / "none.y4m", "--button", *dir / "bad.btn"});
    CHECK(b.exit_code != 0);
    CHECK_TRUE_TEXT(has(b.err, "bad.btn:2: unknown action 'wiggle'"), b.err.c_str());
}

// As a service, a broken configuration is waited out: easecamd blinks the error, and once the
// file is fixed it starts over by itself and works.
TEST(Simulation, BrokenConfigurationIsWaitedOutAndRecoveredFrom) {
    const std::string y4m = *dir / "g.y4m";
    write_gesture(y4m, 80, 60, 10, 20, 10);
    spit(*dir / "s.btn", "f0 press\nf1 release\nf35 press\nf36 release\n");
    const std::string conf = *dir / "easecamd.conf";
    spit(conf, "[take]\nmax_seconds = forever\n");
    const std::string log = *dir / "log.txt";
    const pid_t pid = test::spawn_process({EASECAMD, "--sim", "--config", conf, "--on-bad-config", "wait", "--frames",
                                           y4m, "--button", *dir / "s.btn", "--store", *dir / "st"},
                                          log);
    usleep(1500000);
    int status = 0;
    CHECK_EQUAL(0, waitpid(pid, &status, WNOHANG));  // still waiting
    CHECK_TRUE_TEXT(has(slurp(log), conf + ":2: take.max_seconds must be an integer"), slurp(log).c_str());
    spit(conf, "[take]\nmax_seconds = 20\n");
    pid_t done = 0;
    for (int i = 0; i < 300 && (done = waitpid(pid, &status, WNOHANG)) == 0; ++i) usleep(100000);
    if (done == 0) kill(pid, SIGKILL);
    CHECK_TRUE_TEXT(done == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0, slurp(log).c_str());
    CHECK(has(slurp(log), "is fixed: starting over"));
    CHECK_EQUAL(1u, takes_in(*dir / "st").size());
}

// SIGKILL while easecamd records, analyses and stores: afterwards the store opens, repairs
// whatever was half-done, and every take in it verifies completely.
TEST(Simulation, SigkillNeverLeavesABrokenTake) {
    const std::string y4m = *dir / "g.y4m";
    write_gesture(y4m, 80, 60, 8, 16, 8);  // 32 frames
    spit(*dir / "s.btn",
         "f0 press\nf1 release\nf14 press\nf15 release\n"
         "f16 press\nf17 release\nf30 press\nf31 release\n");
    const std::string store_dir = *dir / "store";
    const std::vector<std::string> argv{EASECAMD, "--sim", "--frames", y4m, "--button", *dir / "s.btn",
                                        "--store", store_dir, "--log-level", "error"};
    // How long an undisturbed run takes, to spread the kills over all of it.
    timespec t0{}, t1{};
    clock_gettime(CLOCK_MONOTONIC, &t0);
    auto full = run_process(argv);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    CHECK_TRUE_TEXT(full.exit_code == 0, describe(full).c_str());
    const long run_us = (t1.tv_sec - t0.tv_sec) * 1000000L + (t1.tv_nsec - t0.tv_nsec) / 1000;

    constexpr int kRounds = 30;
    std::mt19937 rng(2024);
    int killed = 0, finished = 0;
    std::size_t takes = takes_in(store_dir).size();
    for (int round = 0; round < kRounds; ++round) {
        const pid_t pid = test::spawn_process(argv);
        usleep(static_cast<useconds_t>(rng() % static_cast<unsigned>(run_us * 8 / 10 + 1)));
        kill(pid, SIGKILL);
        int status = 0;
        waitpid(pid, &status, 0);
        if (WIFSIGNALED(status)) ++killed;
        else ++finished;
        // What the device does on its next start: open (repairing), then every take verifies.
        auto store = store::TakeStore::open(store_dir);
        CHECK_TRUE_TEXT(store.ok(), store.ok() ? "" : store.error().message.c_str());
        auto ids = store->list();
        for (store::TakeId id : ids.value()) {
            auto t = store->read(id, store::Verify::kAll);
            CHECK_TRUE_TEXT(t.ok(), t.ok() ? "" : t.error().message.c_str());
        }
        CHECK(ids->size() >= takes);  // nothing stored earlier is lost
        takes = ids->size();
    }
    CHECK_TRUE_TEXT(killed >= kRounds / 4, ("killed " + std::to_string(killed) + ", run " + std::to_string(run_us) + " us").c_str());
    UT_PRINT(("SIGKILL rounds: " + std::to_string(kRounds) + " (" + std::to_string(killed) + " killed mid-run, " +
              std::to_string(finished) + " had finished), " + std::to_string(takes) +
              " takes in the store, all verified after every kill")
                 .c_str());
}
