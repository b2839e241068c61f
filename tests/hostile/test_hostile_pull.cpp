// Hostile tests (label hostile): the library against what `list` says and what `pull` does on
// a nearly full disk or with leftovers (docs/reliability.md; among them `pull 2 2 2`).
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hostile/hostile_support.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::test;
using namespace easecam::test::hostile;
namespace fs = std::filesystem;

namespace {

// `list --json` of the appliance against `library`: the first take's object.
nlohmann::json listed(const Appliance& a, const std::string& library, const std::string& scratch) {
    auto r = run_command(host_tool({"list", "--json", "--port", a.link(), "-o", library}), scratch);
    CHECK_EQUAL_TEXT(0, r.status, r.err.c_str());
    auto j = nlohmann::json::parse(r.out);
    CHECK_EQUAL(1u, j.size());
    return j[0];
}

std::string list_notes(const Appliance& a, const std::string& library, const std::string& scratch) {
    auto r = run_command(host_tool({"list", "--port", a.link(), "-o", library}), scratch);
    CHECK_EQUAL_TEXT(0, r.status, r.err.c_str());
    return r.out.substr(r.out.find("take-000001"));
}

uint64_t bytes_under(const std::string& dir) {
    uint64_t n = 0;
    std::error_code ec;
    for (const auto& e : fs::recursive_directory_iterator(dir, ec))
        if (e.is_regular_file()) n += e.file_size();
    return n;
}

}  // namespace

TEST_GROUP(HostilePull) {
    std::unique_ptr<ScratchDir> dir;
    std::string video;
    void setup() override {
        dir = std::make_unique<ScratchDir>("easecam-hostile-pull");
        video = *dir / "gesture.y4m";
        make_gesture_video(video);
    }
    void teardown() override { dir.reset(); }
};

// Defect 10: `list` said "pulled" for a take pulled without its frames and for another
// appliance's take of the same id.
TEST(HostilePull, ListSaysWhatTheLibraryReallyHolds) {
    Appliance a(*dir, "a", video);
    CHECK_TRUE_TEXT(a.ok(), a.why().c_str());
    const std::string library = *dir / "library";
    auto pull = run_command(host_tool({"pull", "--port", a.link(), "-o", library}), dir->path());
    CHECK_EQUAL_TEXT(0, pull.status, pull.err.c_str());
    auto j = listed(a, library, dir->path());
    CHECK_TRUE(j["frames_stored"].get<bool>());
    CHECK_FALSE_TEXT(j["pulled"].get<bool>(), j.dump().c_str());
    STRCMP_EQUAL("pulled-without-frames", j["library"].get<std::string>().c_str());
    STRCMP_CONTAINS("pulled-without-frames", list_notes(a, library, dir->path()).c_str());

    pull = run_command(host_tool({"pull", "--frames", "--port", a.link(), "-o", library}), dir->path());
    CHECK_EQUAL_TEXT(0, pull.status, pull.err.c_str());
    j = listed(a, library, dir->path());
    CHECK_TRUE_TEXT(j["pulled"].get<bool>(), j.dump().c_str());
    STRCMP_EQUAL("pulled", j["library"].get<std::string>().c_str());

    // another appliance's take-000001 (recorded at another time) in a second library
    Appliance b(*dir, "b", video);
    CHECK_TRUE_TEXT(b.ok(), b.why().c_str());
    const std::string other = *dir / "other-library";
    pull = run_command(host_tool({"pull", "--port", b.link(), "-o", other}), dir->path());
    CHECK_EQUAL_TEXT(0, pull.status, pull.err.c_str());
    j = listed(a, other, dir->path());
    CHECK_FALSE_TEXT(j["pulled"].get<bool>(), j.dump().c_str());
    STRCMP_EQUAL("library-has-other-take", j["library"].get<std::string>().c_str());
    const std::string notes = list_notes(a, other, dir->path());
    STRCMP_CONTAINS("library-has-other-take", notes.c_str());
    CHECK_FALSE_TEXT(notes.find("pulled") != std::string::npos, notes.c_str());
}

// Defect 13: leftovers in partial/ were never removed; defect 14: `pull 1 1 1` exited 1.
TEST(HostilePull, PullRemovesStaleDownloadsAndTakesEachIdOnce) {
    Appliance a(*dir, "a", video);
    CHECK_TRUE_TEXT(a.ok(), a.why().c_str());
    const std::string library = *dir / "library";
    auto pull = run_command(host_tool({"pull", "--frames", "--port", a.link(), "-o", library, "1", "1", "take-000001"}),
                            dir->path());
    CHECK_EQUAL_TEXT(0, pull.status, pull.err.c_str());
    STRCMP_CONTAINS("1 pulled", pull.out.c_str());

    // a download of a take the device no longer has, one of a take complete here, a user's file
    fs::create_directories(library + "/partial/take-000009");
    spit(library + "/partial/take-000009/frames.y4m", std::string(4096, 'x'));
    fs::create_directories(library + "/partial/take-000001");
    spit(library + "/partial/take-000001/frames.y4m", std::string(4096, 'y'));
    spit(library + "/partial/notes.txt", "mine\n");
    pull = run_command(host_tool({"pull", "--port", a.link(), "-o", library}), dir->path());
    CHECK_EQUAL_TEXT(0, pull.status, pull.err.c_str());
    CHECK_FALSE_TEXT(fs::exists(library + "/partial/take-000009"), "a download of a take the device lost stayed");
    CHECK_FALSE_TEXT(fs::exists(library + "/partial/take-000001"), "a download of a complete take stayed");
    STRCMP_EQUAL("mine\n", slurp(library + "/partial/notes.txt").c_str());
}

// Defect 13: the library found out that the disk was too small only after the whole download.
TEST(HostilePull, ATooSmallDiskIsFoundBeforeTheDownload) {
    Appliance a(*dir, "a", video, 60);
    CHECK_TRUE_TEXT(a.ok(), a.why().c_str());
    const std::string mnt = *dir / "small-disk";
    fs::create_directories(mnt);
    // 9 MiB: the take without frames fits beside the store's 8 MiB reserve; with its 1.15 MB of
    // frames (twice: the download and the library copy) it does not.
    if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=9m") != 0) {
        std::printf("\nSKIPPED HostilePull small disk: mounting a tmpfs needs root (%s)\n", std::strerror(errno));
        return;
    }
    const std::string library = mnt + "/library";
    auto full = run_command(host_tool({"pull", "--frames", "--port", a.link(), "-o", library}), dir->path());
    auto small = run_command(host_tool({"pull", "--port", a.link(), "-o", library}), dir->path());
    const uint64_t partial = bytes_under(library + "/partial");
    ::umount2(mnt.c_str(), MNT_DETACH);
    CHECK_EQUAL_TEXT(1, full.status, full.err.c_str());
    STRCMP_CONTAINS("not enough free space", full.err.c_str());
    STRCMP_CONTAINS("this pull needs", full.err.c_str());
    CHECK_EQUAL_TEXT(0u, partial, "bytes were downloaded before the space was checked");
    CHECK_EQUAL_TEXT(0, small.status, small.err.c_str());
    STRCMP_CONTAINS("1 pulled", small.out.c_str());
}

// Defect 13: `pull --frames` after a pull without frames read the whole frames.y4m into memory.
TEST(HostilePull, AddingFramesLaterDoesNotHoldThemInMemory) {
    const std::string big = *dir / "big.y4m";
    make_gesture_video(big, "20,60,20", "320x240");  // 100 frames of 76.8 kB
    Appliance a(*dir, "a", big, 90);                 // a take of ~90 of them: ~7 MB
    CHECK_TRUE_TEXT(a.ok(), a.why().c_str());
    const std::string library = *dir / "library";
    long without_kb = 0, with_kb = 0;
    auto first = run_measured(host_tool({"pull", "-q", "--port", a.link(), "-o", library}), dir->path(), without_kb);
    CHECK_EQUAL_TEXT(0, first.status, first.err.c_str());
    auto second = run_measured(host_tool({"pull", "-q", "--frames", "--port", a.link(), "-o", library}), dir->path(), with_kb);
    CHECK_EQUAL_TEXT(0, second.status, second.err.c_str());
    const auto frames = fs::file_size(library + "/takes/take-000001/frames.y4m");
    CHECK(frames > 5'000'000);
    std::printf("\npull peak RSS: %ld kB without frames, %ld kB adding %ju kB of frames\n", without_kb, with_kb,
                static_cast<uintmax_t>(frames / 1024));
#ifdef EASECAM_SANITIZED
    // ASan's quarantine keeps every freed chunk reply for a while: RSS follows the bytes moved.
    std::printf("(not judged under the sanitizers)\n");
#else
    // the frames pass through a 1 MiB buffer: far less than half the file on top of the first pull
    CHECK_TRUE_TEXT(with_kb < without_kb + static_cast<long>(frames / 1024 / 2), "the frames were held in memory");
#endif
}
