// The real programs over pseudo-terminals: easecamd --sim records two takes from synthetic
// frames, the real `easecam pull` copies them, and the library's files equal the device's byte
// for byte; then the same through the fault relay at a byte-error rate of 1 in 1,000 with
// stalls, and through a line that is cut mid-transfer (the pull fails clearly, the next one
// resumes and ends byte-exact).
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/common/take_store.h"
#include "protocol/process.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::test;

namespace {


std::vector<std::string> host_tool(std::vector<std::string> args) {
    args.insert(args.begin(), EASECAM_HOST_TOOL);
    return args;
}

// Everything of a take folder that must be equal: the manifest and every file it lists.
void check_same_take(const std::string& device_store, const std::string& library, store::TakeId id) {
    const std::string name = store::take_dir_name(id);
    const std::string dev = device_store + "/takes/" + name, lib = library + "/takes/" + name;
    for (const char* f : {"MANIFEST", "analysis.json", "frames.y4m"}) {
        const std::string a = slurp(dev + "/" + f), b = slurp(lib + "/" + f);
        CHECK_TRUE_TEXT(!a.empty(), (dev + "/" + f + " is empty").c_str());
        if (a != b) FAIL((name + "/" + f + " differs between the device and the library").c_str());
    }
}

}  // namespace

TEST_GROUP(LinkSim) {
    std::unique_ptr<ScratchDir> dir;
    std::unique_ptr<Child> daemon;
    std::string link, store_dir;

    void setup() override {
        dir = std::make_unique<ScratchDir>("easecam-linksim");
        store_dir = *dir / "device-store";
        link = *dir / "easecam.pty";
        const std::string frames = *dir / "gesture.y4m";
        const std::string synth = std::string(EASECAM_SYNTH_TOOL) + " -o " + frames + " --frames 15,40,15 >/dev/null 2>&1";
        CHECK_EQUAL(0, std::system(synth.c_str()));
        // two takes: press, gesture, press; twice
        spit(*dir / "takes.btn", "f2 press\nf3 release\nf30 press\nf31 release\nf35 press\nf36 release\nf65 press\nf66 release\n");
        daemon = std::make_unique<Child>(
            std::vector<std::string>{EASECAM_DAEMON, "--sim", "--frames", frames, "--button", *dir / "takes.btn",
                                     "--link", link, "--store", store_dir, "--stay"},
            *dir / "daemon.out", *dir / "daemon.err");
        CHECK(daemon->started());
        CHECK_TRUE_TEXT(wait_for_path(link, 10000), "easecamd made no link");
        // wait until both takes are stored and the appliance is idle
        for (int i = 0; i < 300; ++i) {
            auto r = run_command(host_tool({"info", "--json", "--port", link}), dir->path(), 10000);
            if (r.status == 0) {
                auto j = nlohmann::json::parse(r.out);
                if (j["takes"] == 2 && j["state"] == "idle") return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        FAIL(("easecamd did not store two takes: " + slurp(*dir / "daemon.err")).c_str());
    }
    void teardown() override {
        daemon.reset();
        dir.reset();
    }
    std::unique_ptr<Child> relay(const std::string& host_link, std::vector<std::string> extra) {
        std::vector<std::string> argv{EASECAM_RELAY_TOOL, "--device", link, "--host-link", host_link, "--seed", "5"};
        argv.insert(argv.end(), extra.begin(), extra.end());
        auto r = std::make_unique<Child>(argv, *dir / "relay.out", *dir / "relay.err");
        CHECK_TRUE_TEXT(wait_for_path(host_link, 5000), "the relay made no link");
        return r;
    }
};

TEST(LinkSim, RecordTwoTakesPullThemByteForByte) {
    const std::string lib = *dir / "library";
    auto r = run_command(host_tool({"pull", "--port", link, "-o", lib, "--frames"}), dir->path());
    CHECK_EQUAL_TEXT(0, r.status, r.err.c_str());
    STRCMP_CONTAINS("2 pulled", r.out.c_str());
    check_same_take(store_dir, lib, 1);
    check_same_take(store_dir, lib, 2);
    // syncing twice pulls nothing new
    auto again = run_command(host_tool({"pull", "--port", link, "-o", lib, "--frames"}), dir->path());
    CHECK_EQUAL(0, again.status);
    STRCMP_CONTAINS("0 pulled, 0 repaired, 2 already", again.out.c_str());
    // the list says so, and has the curve summary
    auto list = run_command(host_tool({"list", "--json", "--port", link, "-o", lib}), dir->path());
    CHECK_EQUAL(0, list.status);
    auto j = nlohmann::json::parse(list.out);
    CHECK_EQUAL(2u, j.size());
    CHECK(j[0]["pulled"] == true);
    CHECK(j[0]["segment"].is_object());
    CHECK(j[0]["sparkline"].size() > 0);
    // and how many gestures each take holds, as its analysis on the appliance found them
    for (store::TakeId id : {1u, 2u}) {
        const auto a = nlohmann::json::parse(slurp(store_dir + "/takes/" + store::take_dir_name(id) + "/analysis.json"));
        CHECK_EQUAL(a["gestures"].size(), j[id - 1]["gestures"].get<std::size_t>());
    }
    CHECK(j[0]["gestures"].get<int>() >= 1);
    // a damaged local copy is found and pulled again
    const std::string frames = lib + "/takes/take-000002/frames.y4m";
    std::string bytes = slurp(frames);
    bytes[bytes.size() - 100] ^= 0x01;
    spit(frames, bytes);
    auto repair = run_command(host_tool({"pull", "--port", link, "-o", lib, "--frames"}), dir->path());
    CHECK_EQUAL_TEXT(0, repair.status, repair.err.c_str());
    STRCMP_CONTAINS("1 repaired", repair.out.c_str());
    check_same_take(store_dir, lib, 2);
}

TEST(LinkSim, FindsTheApplianceAndDeletesOnlyWhatIsSafe) {
    ::setenv("EASECAM_SCAN", link.c_str(), 1);
    auto devices = run_command(host_tool({"devices", "--json"}), dir->path());
    auto info = run_command(host_tool({"info", "--json"}), dir->path());  // no --port: the one attached
    ::unsetenv("EASECAM_SCAN");
    CHECK_EQUAL_TEXT(0, devices.status, devices.err.c_str());
    auto found = nlohmann::json::parse(devices.out);
    bool ours = false;
    for (const auto& d : found) ours = ours || (d["port"] == link && d["model"] == "easecam-sim");
    CHECK_TRUE_TEXT(ours, devices.out.c_str());
    CHECK_EQUAL_TEXT(0, info.status, info.err.c_str());
    CHECK(nlohmann::json::parse(info.out)["takes"] == 2);

    const std::string lib = *dir / "library";
    auto refused = run_command(host_tool({"rm", "--port", link, "-o", lib, "1"}), dir->path());
    CHECK_EQUAL(1, refused.status);
    STRCMP_CONTAINS("is not complete in", refused.err.c_str());
    auto pulled = run_command(host_tool({"pull", "--port", link, "-o", lib, "--frames", "1"}), dir->path());
    CHECK_EQUAL_TEXT(0, pulled.status, pulled.err.c_str());
    auto removed = run_command(host_tool({"rm", "--port", link, "-o", lib, "take-000001"}), dir->path());
    CHECK_EQUAL_TEXT(0, removed.status, removed.err.c_str());
    STRCMP_CONTAINS("deleted take-000001", removed.out.c_str());
    auto list = run_command(host_tool({"list", "--json", "--port", link}), dir->path());
    auto j = nlohmann::json::parse(list.out);
    CHECK_EQUAL(1u, j.size());
    CHECK(j[0]["id"] == 2);
    auto bad_id = run_command(host_tool({"pull", "--port", link, "-o", lib, "nine"}), dir->path());
    CHECK_EQUAL(2, bad_id.status);
    auto gone = run_command(host_tool({"pull", "--port", link, "-o", lib, "1"}), dir->path());
    CHECK_EQUAL(1, gone.status);
    STRCMP_CONTAINS("no take-000001 on the device", gone.err.c_str());
}

TEST(LinkSim, PullsThroughOneByteErrorInAThousandWithStalls) {
    const std::string host_link = *dir / "bad-cable.pty";
    auto bad = relay(host_link, {"--rate", "0.001", "--stall-every", "300000", "--stall-ms", "400"});
    const std::string lib = *dir / "library";
    auto r = run_command(host_tool({"pull", "--port", host_link, "-o", lib, "--frames", "-v"}), dir->path());
    CHECK_EQUAL_TEXT(0, r.status, r.err.substr(r.err.size() > 2000 ? r.err.size() - 2000 : 0).c_str());
    check_same_take(store_dir, lib, 1);
    check_same_take(store_dir, lib, 2);
    bad->terminate();
    CHECK_EQUAL(0, bad->wait(5000));
    const std::string stats = slurp(*dir / "relay.err");
    UT_PRINT(stats.c_str());
    STRCMP_CONTAINS("stalls", stats.c_str());
    CHECK(stats.find("(0 flipped, 0 dropped") == std::string::npos);  // faults did happen
    STRCMP_CONTAINS("repeated", r.err.c_str());
}

TEST(LinkSim, ACutLineFailsClearlyAndTheNextPullResumes) {
    const std::string host_link = *dir / "cut-cable.pty";
    auto cable = relay(host_link, {"--cut-after", "400000"});
    const std::string lib = *dir / "library";
    auto first = run_command(host_tool({"pull", "--port", host_link, "-o", lib, "--frames"}), dir->path());
    CHECK_EQUAL(1, first.status);
    STRCMP_CONTAINS("easecam pull: ", first.err.c_str());
    STRCMP_CONTAINS("lost the link", first.err.c_str());
    STRCMP_CONTAINS("run the same command again to resume", first.err.c_str());
    CHECK(wait_for_path(host_link, 5000));  // plugged in again
    auto second = run_command(host_tool({"pull", "--port", host_link, "-o", lib, "--frames"}), dir->path());
    CHECK_EQUAL_TEXT(0, second.status, second.err.c_str());
    check_same_take(store_dir, lib, 1);
    check_same_take(store_dir, lib, 2);
    // it resumed: the second run fetched less than both takes' files (about 1.1 MB)
    UT_PRINT(second.out.c_str());
    CHECK(second.out.find(" MB fetched") == std::string::npos);
}

// `easecam config set` end to end: checked as the file is, saved beside the store, applied now,
// from the next take or after a restart, and still in force after easecamd starts again.
TEST(LinkSim, ConfigSetIsCheckedSavedAndSurvivesARestart) {
    const auto config = [&](std::vector<std::string> args) {
        args.insert(args.begin(), "config");
        args.push_back("--port");
        args.push_back(link);
        return run_command(host_tool(args), dir->path(), 20000);
    };
    auto next_take = config({"set", "take.max_seconds", "20"});
    CHECK_EQUAL_TEXT(0, next_take.status, next_take.err.c_str());
    STRCMP_EQUAL("take.max_seconds = 20 (from the next take on)\n", next_take.out.c_str());
    STRCMP_EQUAL("20\n", config({"get", "take.max_seconds"}).out.c_str());
    auto now = config({"set", "log.level", "debug"});
    STRCMP_EQUAL("log.level = debug\n", now.out.c_str());
    auto restart = config({"set", "camera.fps", "60"});
    CHECK_EQUAL_TEXT(0, restart.status, restart.err.c_str());
    STRCMP_CONTAINS("camera.fps = 60 (saved; takes effect when easecamd restarts)", restart.out.c_str());
    auto listing = config({"get"});
    STRCMP_CONTAINS("[in force until easecamd restarts: 30]", listing.out.c_str());
    CHECK(nlohmann::json::parse(config({"get", "--json"}).out)["camera.fps"] == "60");
    // refusals: a bad value (the file's message), a key the link may not change, one the
    // command line sets, an unknown key; each exit 2, and none of them is saved
    auto bad = config({"set", "take.max_seconds", "0"});
    CHECK_EQUAL(2, bad.status);
    STRCMP_CONTAINS("easecam config: take.max_seconds: take.max_seconds must be an integer from 1 to 600, not '0'",
                    bad.err.c_str());
    auto link_key = config({"set", "link.device", "/dev/ttyUSB0"});
    CHECK_EQUAL(2, link_key.status);
    STRCMP_CONTAINS("configuration file", link_key.err.c_str());
    auto cli_key = config({"set", "camera.frames", "other.y4m"});
    CHECK_EQUAL(2, cli_key.status);
    STRCMP_CONTAINS("easecamd's command line (--frames)", cli_key.err.c_str());
    CHECK_EQUAL(2, config({"set", "camera.fsp", "60"}).status);
    const std::string settings = *dir / "easecamd-settings.conf";
    const std::string saved = slurp(settings);
    STRCMP_CONTAINS("[take]\nmax_seconds = 20\n", saved.c_str());
    STRCMP_CONTAINS("[camera]\nfps = 60\n", saved.c_str());
    CHECK(saved.find("ttyUSB0") == std::string::npos);

    // easecamd starts again (the same command line): the saved values are in force
    daemon.reset();
    ::unlink(link.c_str());
    daemon = std::make_unique<Child>(
        std::vector<std::string>{EASECAM_DAEMON, "--sim", "--frames", *dir / "gesture.y4m", "--link", link, "--store",
                                 store_dir, "--stay"},
        *dir / "daemon2.out", *dir / "daemon2.err");
    CHECK_TRUE_TEXT(wait_for_path(link, 10000), "easecamd made no link after the restart");
    std::string info_out;
    for (int i = 0; i < 100 && info_out.empty(); ++i) {
        auto info = run_command(host_tool({"info", "--json", "--port", link}), dir->path(), 10000);
        if (info.status == 0) info_out = info.out;
        else std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    CHECK_FALSE(info_out.empty());
    const auto j = nlohmann::json::parse(info_out);
    CHECK(j["config"]["take.max_seconds"] == "20");
    CHECK(j["config"]["camera.fps"] == "60");
    CHECK(j["config"]["log.level"] == "debug");
    CHECK(config({"get"}).out.find("in force until") == std::string::npos);
    STRCMP_CONTAINS("debug", slurp(*dir / "daemon2.err").c_str());  // log.level = debug from the start
}
