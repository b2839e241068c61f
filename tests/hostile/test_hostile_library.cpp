// Hostile tests (label hostile): what a careless or hostile user does with the real programs,
// outside the fault, fuzz and soak suites. Each case is a defect that was reproduced on main
// once; the test fails on that code and passes now. This file: folders that are not a library
// or store, and a restarted appliance's takes.
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/common/take_store.h"
#include "hostile/hostile_support.h"
#include "protocol/process.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::test;
using namespace easecam::test::hostile;
namespace fs = std::filesystem;

namespace {

// A user's folder that happens to have tmp/ and trash/ subfolders, as render folders do.
void make_users_folder(const std::string& p) {
    fs::create_directories(p + "/tmp");
    fs::create_directories(p + "/trash/old");
    spit(p + "/tmp/render.exr", "precious\n");
    spit(p + "/trash/old.ma", "x\n");
    spit(p + "/trash/old/scene.blend", "y\n");
    spit(p + "/notes.txt", "z\n");
}

// Everything make_users_folder() put there is still there, and nothing was added.
void check_users_folder_untouched(const std::string& p, const std::string& what) {
    for (const char* f : {"tmp/render.exr", "trash/old.ma", "trash/old/scene.blend", "notes.txt"})
        CHECK_TRUE_TEXT(fs::exists(p + "/" + f), (what + ": " + f + " was deleted").c_str());
    STRCMP_EQUAL("precious\n", slurp(p + "/tmp/render.exr").c_str());
    for (const char* f : {"STORE", "LOCK", "next-id", "takes", "partial"})
        CHECK_FALSE_TEXT(fs::exists(p + "/" + f), (what + ": " + f + " was created in the user's folder").c_str());
}

}  // namespace

TEST_GROUP(HostileFolders) {
    std::unique_ptr<ScratchDir> dir;
    void setup() override { dir = std::make_unique<ScratchDir>("easecam-hostile"); }
    void teardown() override { dir.reset(); }
};

// Defect 1: `pull -o DIR` on an ordinary folder deleted DIR/tmp/* and DIR/trash/*, even though
// the command then failed.
TEST(HostileFolders, PullIntoAnOrdinaryFolderIsRefusedAndDeletesNothing) {
    const std::string p = *dir / "P";
    make_users_folder(p);
    auto r = run_command(host_tool({"pull", "--port", "/nonexistent", "-o", p}), dir->path());
    CHECK_TRUE_TEXT(r.status != 0, r.out.c_str());
    STRCMP_CONTAINS("is not an easecam take store", r.err.c_str());
    STRCMP_CONTAINS("notes.txt", r.err.c_str());  // says what is in the way
    check_users_folder_untouched(p, "pull -o");
}

TEST(HostileFolders, RmAndTheLibraryVariableRefuseAnOrdinaryFolderToo) {
    const std::string p = *dir / "P";
    make_users_folder(p);
    auto rm = run_command(host_tool({"rm", "--port", "/nonexistent", "-o", p, "1"}), dir->path());
    CHECK(rm.status != 0);
    check_users_folder_untouched(p, "rm -o");

    ::setenv("EASECAM_LIBRARY", p.c_str(), 1);
    auto pull = run_command(host_tool({"pull", "--port", "/nonexistent"}), dir->path());
    ::unsetenv("EASECAM_LIBRARY");
    CHECK(pull.status != 0);
    STRCMP_CONTAINS("is not an easecam take store", pull.err.c_str());
    check_users_folder_untouched(p, "EASECAM_LIBRARY");
}

TEST(HostileFolders, TheDeviceRefusesAnOrdinaryFolderAsItsStore) {
    const std::string p = *dir / "P";
    make_users_folder(p);
    store::StoreOptions o;
    auto s = store::TakeStore::open(p, o);
    CHECK_FALSE(s.ok());
    STRCMP_CONTAINS("is not an easecam take store", s.error().message.c_str());
    check_users_folder_untouched(p, "TakeStore::open");
}

TEST(HostileFolders, AnEmptyFolderOrAnInterruptedCreationBecomesAStore) {
    const std::string empty = *dir / "empty";
    fs::create_directories(empty);
    CHECK(store::TakeStore::open(empty, {}).ok());
    CHECK(fs::exists(empty + "/STORE"));

    // creation stopped after LOCK and the empty folders, before STORE: completed
    const std::string half = *dir / "half";
    fs::create_directories(half + "/takes");
    fs::create_directories(half + "/tmp");
    spit(half + "/LOCK", "");
    spit(half + "/STORE.tmp", "easecam-take-st");  // killed while writing the marker
    auto s = store::TakeStore::open(half, {});
    CHECK_TRUE_TEXT(s.ok(), s.ok() ? "" : s.error().message.c_str());

    // ... but not when something else sits in those folders
    const std::string odd = *dir / "odd";
    fs::create_directories(odd + "/tmp");
    spit(odd + "/LOCK", "");
    spit(odd + "/tmp/keep.txt", "k");
    CHECK_FALSE(store::TakeStore::open(odd, {}).ok());
    CHECK(fs::exists(odd + "/tmp/keep.txt"));
}

// Repair on open removes what the store itself left (an uncommitted take-N.partial/, a
// take-N/ being removed), never anything else a user put in tmp/ or trash/.
TEST(HostileFolders, RepairInARealStoreTouchesOnlyItsOwnLeftovers) {
    const std::string root = *dir / "store";
    { CHECK(store::TakeStore::open(root, {}).ok()); }
    fs::create_directories(root + "/tmp/take-000007.partial");
    spit(root + "/tmp/take-000007.partial/frames.y4m", "half a take");
    fs::create_directories(root + "/trash/take-000003");
    spit(root + "/trash/take-000003/MANIFEST", "going");
    spit(root + "/tmp/render.exr", "precious\n");
    fs::create_directories(root + "/trash/mine");
    spit(root + "/trash/mine/a.txt", "a");
    auto s = store::TakeStore::open(root, {});
    CHECK_TRUE_TEXT(s.ok(), s.ok() ? "" : s.error().message.c_str());
    CHECK_FALSE(fs::exists(root + "/tmp/take-000007.partial"));
    CHECK_FALSE(fs::exists(root + "/trash/take-000003"));
    STRCMP_EQUAL("precious\n", slurp(root + "/tmp/render.exr").c_str());
    CHECK(fs::exists(root + "/trash/mine/a.txt"));
    CHECK_EQUAL(8u, s->next_id());  // ids seen in tmp/ and trash/ are still never reused
}

// Defect 2: a restarted easecamd served none of its stored takes until its first state change
// (the link made its catalogue before the store was open).
TEST_GROUP(HostileRestart) {
    std::unique_ptr<ScratchDir> dir;
    void setup() override { dir = std::make_unique<ScratchDir>("easecam-hostile-restart"); }
    void teardown() override { dir.reset(); }
};

TEST(HostileRestart, ARestartedApplianceServesTheTakesItStoredBefore) {
    const std::string frames = *dir / "gesture.y4m";
    const std::string synth = std::string(EASECAM_SYNTH_TOOL) + " -o " + frames + " --frames 15,40,15 >/dev/null 2>&1";
    CHECK_EQUAL(0, std::system(synth.c_str()));
    spit(*dir / "take.btn", "f2 press\nf3 release\nf30 press\nf31 release\n");
    const std::string store_dir = *dir / "device-store", link = *dir / "easecam.pty";
    auto first = run_command({EASECAM_DAEMON, "--sim", "--frames", frames, "--button", *dir / "take.btn", "--link",
                              link, "--store", store_dir},
                             dir->path());
    CHECK_EQUAL_TEXT(0, first.status, first.err.c_str());
    CHECK(fs::exists(store_dir + "/takes/take-000001/MANIFEST"));

    // the second run presses nothing: its state never changes
    Child daemon({EASECAM_DAEMON, "--sim", "--frames", frames, "--link", link, "--store", store_dir, "--stay"},
                 *dir / "daemon.out", *dir / "daemon.err");
    CHECK(daemon.started());
    CHECK_TRUE_TEXT(wait_for(link, 10000), "easecamd made no link");
    auto list = run_command(host_tool({"list", "--json", "--port", link, "-o", *dir / "library"}), dir->path());
    CHECK_EQUAL_TEXT(0, list.status, list.err.c_str());
    auto takes = nlohmann::json::parse(list.out);
    CHECK_EQUAL_TEXT(1u, takes.size(), list.out.c_str());
    auto info = run_command(host_tool({"info", "--json", "--port", link}), dir->path());
    CHECK_EQUAL_TEXT(0, info.status, info.err.c_str());
    CHECK_EQUAL_TEXT(1, nlohmann::json::parse(info.out)["takes"].get<int>(), info.out.c_str());
    auto pull = run_command(host_tool({"pull", "--port", link, "-o", *dir / "library"}), dir->path());
    CHECK_EQUAL_TEXT(0, pull.status, pull.err.c_str());
    STRCMP_CONTAINS("1 pulled", pull.out.c_str());
}
