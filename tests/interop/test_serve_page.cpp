// `easecam serve`'s page in headless Chromium (Debian's chromium), driven by
// tests/interop/serve_page.mjs over the DevTools protocol: the demo's take (scripts/demo.sh:
// rendered, recorded by the simulated appliance, pulled with its frames) is listed, its take
// view draws its curves (the DOM, and the pixels of a screenshot), a mouse drag of the
// segment's end re-cuts the take in the library, the export form downloads the glTF that
// `easecam export` writes and the glTF-Validator accepts, and the live view connects to the
// appliance. Skips loudly without Chromium, node or the validator (install-deps --with-interop).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cairo.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/common/take_store.h"
#include "support/scratch_dir.h"
#include "support/subprocess.h"

#include <CppUTest/TestHarness.h>

namespace fs = std::filesystem;
using easecam::test::ScratchDir;
using easecam::test::slurp;
using nlohmann::json;

namespace {

std::optional<std::string> find_program(const std::string& name) {
    const char* path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "/usr/bin:/bin");
    for (std::string d; std::getline(dirs, d, ':');) {
        const fs::path p = fs::path(d) / name;
        std::error_code ec;
        if (fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return p.string();
    }
    return std::nullopt;
}

std::string npm_prefix() {
    if (const char* p = std::getenv("EASECAM_NPM_PREFIX")) return p;
    if (const char* x = std::getenv("XDG_CACHE_HOME")) return std::string(x) + "/easecam/npm";
    if (const char* h = std::getenv("HOME")) return std::string(h) + "/.cache/easecam/npm";
    return {};
}

void skip(const std::string& why) {
    UT_PRINT(("SKIPPED: " + why).c_str());
    std::printf("\nSKIPPED: %s\n", why.c_str());
}

// Programs started for the test. A failed CHECK leaves the test by longjmp, past destructors:
// the group's teardown stops what is left.
std::vector<pid_t> g_started;

void stop_process(pid_t pid) {
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
}

// A program started for the test, stopped with SIGTERM when the test ends.
struct Background {
    pid_t pid = -1;
    Background(const std::vector<std::string>& argv, const std::string& log)
        : pid(easecam::test::spawn_process(argv, log)) {
        g_started.push_back(pid);
    }
    Background(const Background&) = delete;
    Background& operator=(const Background&) = delete;
    // SIGTERM, then the exit status (-1 when it died of a signal).
    int stop() {
        if (pid <= 0) return -1;
        std::erase(g_started, pid);
        ::kill(pid, SIGTERM);
        int status = 0;
        ::waitpid(pid, &status, 0);
        pid = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    ~Background() { stop(); }
};

// Waits until `log` holds `text` (or `seconds` pass); returns the log.
std::string wait_for(const std::string& log, const std::string& text, int seconds) {
    std::string said;
    for (int i = 0; i < seconds * 10 * EASECAM_TEST_TIME_SCALE; ++i) {
        said = fs::exists(log) ? slurp(log) : "";
        if (said.find(text) != std::string::npos) break;
        ::usleep(100000);
    }
    return said;
}

struct Pixels {
    int width = 0, height = 0;
    long take_coloured = 0;  // the take's curve and bars (#f2b84b)
    long speed_coloured = 0; // v(t) (#8fd18f)
    std::size_t colours = 0;
};

Pixels read_png(const std::string& path) {
    Pixels p;
    cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
    if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
        p.width = cairo_image_surface_get_width(s);
        p.height = cairo_image_surface_get_height(s);
        const int stride = cairo_image_surface_get_stride(s);
        const unsigned char* data = cairo_image_surface_get_data(s);
        std::set<uint32_t> seen;
        const auto near = [](int a, int b) { return std::abs(a - b) <= 12; };
        for (int y = 0; y < p.height; ++y)
            for (int x = 0; x < p.width; ++x) {
                uint32_t px = 0;
                std::memcpy(&px, data + static_cast<std::size_t>(y) * static_cast<std::size_t>(stride) + 4u * static_cast<std::size_t>(x), 4);
                const int r = (px >> 16) & 0xff, g = (px >> 8) & 0xff, b = px & 0xff;
                if (seen.size() < 100000) seen.insert(px & 0xffffff);
                if (near(r, 0xf2) && near(g, 0xb8) && near(b, 0x4b)) ++p.take_coloured;
                if (near(r, 0x8f) && near(g, 0xd1) && near(b, 0x8f)) ++p.speed_coloured;
            }
        p.colours = seen.size();
    }
    cairo_surface_destroy(s);
    return p;
}

}  // namespace

TEST_GROUP(ServePage) {
    void teardown() override {
        for (pid_t pid : g_started) stop_process(pid);
        std::vector<pid_t>().swap(g_started);  // its memory too: CppUTest counts it as a leak
    }
};

TEST(ServePage, TheOperatorBrowsesReCutsAndExportsTheDemosTake) {
    const auto chromium = find_program("chromium");
    const auto node = find_program("node");
    const std::string prefix = npm_prefix();
    if (!chromium || !node) {
        skip("headless Chromium or node not found (Debian packages chromium and nodejs; scripts/install-deps.sh "
             "--with-interop)");
        TEST_EXIT;
    }
    if (!fs::exists(prefix + "/node_modules/gltf-validator/package.json")) {
        skip("glTF-Validator not found in " + prefix + " (scripts/install-deps.sh --with-interop)");
        TEST_EXIT;
    }
    const auto started = std::chrono::steady_clock::now();
    ScratchDir dir("easecam-serve-page");
    // The demo's take, as scripts/demo.sh records it.
    auto synth = easecam::test::run_process({EASECAM_SYNTH_TOOL, "-o", dir / "gesture.y4m", "--ease", "inout", "--dx", "70",
                                             "--frames", "20,45,20"});
    CHECK_EQUAL_TEXT(0, synth.exit_code, synth.err.c_str());
    easecam::test::spit(dir / "take.btn", "f1 press\nf2 release\nf80 press\nf81 release\n");
    const std::string link = dir / "link", library = dir / "library";
    Background appliance({EASECAM_DAEMON, "--sim", "--frames", dir / "gesture.y4m", "--button", dir / "take.btn", "--link",
                          link, "--store", dir / "device", "--stay"},
                         dir / "easecamd.log");
    const std::string said = wait_for(dir / "easecamd.log", "stored", 30);
    CHECK_TEXT(said.find("take 1: stored") != std::string::npos, said.c_str());
    auto pull = easecam::test::run_process({EASECAM_BINARY, "pull", "--frames", "-L", library, "--port", link});
    CHECK_EQUAL_TEXT(0, pull.exit_code, pull.err.c_str());
    const std::string take_dir = library + "/takes/take-000001";
    const json before = json::parse(slurp(take_dir + "/analysis.json"));
    const int ts0 = before["segment"]["ts"].get<int>(), te0 = before["segment"]["te"].get<int>();

    Background serve({EASECAM_BINARY, "serve", "--port-http", "0", "-L", library, "--port", link}, dir / "serve.log");
    const std::string banner = wait_for(dir / "serve.log", "/ (library", 10);
    const std::size_t at = banner.find("http://127.0.0.1:");
    CHECK_TEXT(at != std::string::npos, banner.c_str());
    const std::string url = banner.substr(at, banner.find(' ', at) - at);

    const std::string out = EASECAM_BUILD_DIR "/serve-page";  // kept: the screenshot is the README's
    fs::remove_all(out);
    fs::create_directories(out);
    auto page = easecam::test::run_process(
        {*node, EASECAM_SOURCE_DIR "/tests/interop/serve_page.mjs", *chromium, url, out}, 60);
    CHECK_EQUAL_TEXT(0, page.exit_code, (page.err + page.out).c_str());
    const json seen = json::parse(page.out, nullptr, false);
    CHECK_FALSE_TEXT(seen.is_discarded(), page.out.c_str());
    const std::string said_page = seen.dump();

    // The library lists the demo's take, with its sparkline.
    CHECK_EQUAL_TEXT(1u, seen["library"].size(), said_page.c_str());
    CHECK_EQUAL(1, seen["library"][0]["id"].get<int>());
    CHECK(seen["library"][0]["text"].get<std::string>().find("take-000001") != std::string::npos);
    CHECK(seen["library"][0]["sparkBars"].get<int>() > 10);

    // The take view draws its curves: a path per series, a bar per frame of the move, the keys.
    const json& take = seen["take"];
    const std::string parameter = take["parameter"].get<std::string>();
    CHECK_TEXT(std::count(parameter.begin(), parameter.end(), 'L') == te0 - ts0, said_page.c_str());
    CHECK(take["speed"].get<std::string>().size() > 200);
    CHECK(take["ease"].get<std::string>().size() > 200);
    CHECK_EQUAL(te0 - ts0, take["bars"].get<int>());
    CHECK(take["keys"].get<int>() >= 2);
    CHECK(take["handles"].get<int>() >= 2);
    CHECK_TRUE(take["offsetLine"].get<bool>());
    const std::string segment_text = "segment " + std::to_string(ts0) + ".." + std::to_string(te0);
    CHECK_TEXT(take["legend"].get<std::string>().find(segment_text) != std::string::npos, said_page.c_str());
    CHECK_TEXT(seen["scrubbed"].get<std::string>().rfind("frame 3 ", 0) == 0, said_page.c_str());
    // ... and the screenshot shows them (not a blank page): the take's colour and the speed's.
    const Pixels shot = read_png(out + "/take.png");
    CHECK_EQUAL(1280, shot.width);
    CHECK_EQUAL(960, shot.height);
    CHECK_TEXT(shot.take_coloured > 3000, std::to_string(shot.take_coloured).c_str());
    CHECK_TEXT(shot.speed_coloured > 200, std::to_string(shot.speed_coloured).c_str());
    CHECK(shot.colours > 200);  // the frame under the cursor: a grey ramp at least

    // The drag moved the end 6 frames left (the mouse lands within a frame of it), and the
    // library holds the new cut: the same take, verified, with a shorter curve.
    CHECK_EQUAL(te0, seen["dragFrom"].get<int>());
    const json after = json::parse(slurp(take_dir + "/analysis.json"));
    const int te1 = after["segment"]["te"].get<int>();
    CHECK_EQUAL(ts0, after["segment"]["ts"].get<int>());
    CHECK_TEXT(te1 >= te0 - 7 && te1 <= te0 - 5, after["segment"].dump().c_str());
    CHECK_EQUAL(static_cast<std::size_t>(te1 - ts0), after["timing"].size());
    CHECK_TEXT(seen["afterCut"]["legend"].get<std::string>().find("segment " + std::to_string(ts0) + ".." + std::to_string(te1)) !=
                   std::string::npos,
               said_page.c_str());
    CHECK_EQUAL(te1 - ts0, seen["afterCut"]["bars"].get<int>());
    CHECK(seen["afterCut"]["parameter"] != take["parameter"]);
    auto verified = easecam::store::read_take_dir(take_dir, easecam::store::Verify::kAll);
    CHECK_TRUE_TEXT(verified.ok(), verified.ok() ? "" : verified.error().message.c_str());
    // The cut is the command line's: `easecam cut` to the same segment writes the same curve.
    auto again = easecam::test::run_process({EASECAM_BINARY, "cut", "1", "-L", library, "--ts", std::to_string(ts0), "--te",
                                             std::to_string(te1), "--json"});
    CHECK_EQUAL_TEXT(0, again.exit_code, again.err.c_str());
    CHECK(json::parse(again.out)["timing"] == after["timing"]);

    // The download is what `easecam export` writes, and the glTF-Validator accepts it.
    CHECK_EQUAL(std::string("take-000001.gltf"), seen["download"]["suggested"].get<std::string>());
    const std::string downloaded = out + "/export.gltf";
    CHECK_TEXT(fs::exists(downloaded), said_page.c_str());
    auto ref = easecam::test::run_process({EASECAM_BINARY, "export", "1", "-L", library, "--format", "gltf", "--from", "0,0,0",
                                           "--to", "2,0.5,0", "--fps", "24", "-o", dir / "ref.gltf"});
    CHECK_EQUAL_TEXT(0, ref.exit_code, ref.err.c_str());
    CHECK(slurp(downloaded) == slurp(dir / "ref.gltf"));
    auto valid = easecam::test::run_process({*node, EASECAM_SOURCE_DIR "/tests/interop/validate_gltf.js", prefix, downloaded});
    CHECK_EQUAL_TEXT(0, valid.exit_code, (valid.out + valid.err).c_str());
    const json report = json::parse(valid.out.substr(0, valid.out.find('\n')));
    CHECK_EQUAL(0, report["errors"].get<int>());
    CHECK_EQUAL(0, report["warnings"].get<int>());

    // The live view held the appliance's port while connected, and saw its heartbeats.
    CHECK_TEXT(seen["live"]["state"].get<std::string>().rfind("Connected to " + link, 0) == 0, said_page.c_str());
    CHECK_TEXT(seen["live"]["speed"].get<std::string>().find("idle") != std::string::npos, said_page.c_str());
    CHECK_EQUAL_TEXT(0u, seen["consoleErrors"].size(), said_page.c_str());

    CHECK_EQUAL_TEXT(0, serve.stop(), slurp(dir / "serve.log").c_str());  // SIGTERM stops it cleanly
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    UT_PRINT(("serve page test: " + std::to_string(seconds) + " s").c_str());
}
