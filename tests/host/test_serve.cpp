// `easecam serve`'s routes through a real HTTP client (cpp-httplib's) against the server running
// on a free loopback port, on a scratch library; and `easecam cut` and `rm --local`, the
// command-line twins of the page's re-cut and delete. Bad input of every kind gets a JSON error
// with its HTTP status and leaves the library as it was.
#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "easecam/common/take_store.h"
#include "easecam/common/y4m.h"
#include "export_file.h"
#include "library_edit.h"
#include "protocol/process.h"
#include "protocol/take_fixture.h"
#include "support/scratch_dir.h"
#include "support/subprocess.h"
#include "take_input.h"
#include "take_timing.h"
#include "web_server.h"

#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace fs = std::filesystem;
using easecam::test::ScratchDir;
using easecam::test::slurp;
using nlohmann::json;

namespace {

// CppUTest's leak detector (its operator new) is not thread-safe, and the server answers on a
// pool of threads: it is off in this binary (the asan preset checks for leaks instead).
const bool kLeakDetectorOff = (MemoryLeakWarningPlugin::turnOffNewDeleteOverloads(), true);

// A library of two fixture takes (64x48, 40 frames; take 1 with frames) and the server on it.
struct Served {
    ScratchDir dir{"easecam-serve"};
    std::string library = dir / "library";
    std::unique_ptr<easecam::host::WebServer> server;
    std::thread thread;
    int port = 0;

    // `link_port`: the appliance for the live view (default: nothing there).
    explicit Served(const std::string& link_port = {}) {
        {
            auto store = easecam::store::TakeStore::open(library);
            CHECK_TRUE_TEXT(store.ok(), store.ok() ? "" : store.error().message.c_str());
            easecam::test::make_fixture_take(*store, {});
            easecam::test::FixtureTake second;
            second.seed = 7;
            second.with_frames = false;
            easecam::test::make_fixture_take(*store, second);
        }  // the store's lock goes with it: the server opens the library for each change
        easecam::host::ServeOptions options;
        options.library = library;
        options.link.port = link_port.empty() ? dir / "no-appliance" : link_port;
        options.link.timeout_ms = link_port.empty() ? 50 : 500;
        options.link.retries = link_port.empty() ? 0 : 6;
        server = std::make_unique<easecam::host::WebServer>(options);
        auto bound = server->bind(0);
        CHECK_TRUE_TEXT(bound.ok(), bound.ok() ? "" : bound.error().message.c_str());
        port = *bound;
        thread = std::thread([this] { (void)server->run(); });
    }
    ~Served() {
        server->stop();
        thread.join();
    }
    httplib::Client client() const {
        httplib::Client c("127.0.0.1", port);
        c.set_connection_timeout(5);
        c.set_read_timeout(20);
        return c;
    }
    std::string analysis(int id) const {
        return slurp(library + "/takes/" + easecam::store::take_dir_name(static_cast<uint32_t>(id)) + "/analysis.json");
    }
};

json body_of(const httplib::Result& r) {
    CHECK_TRUE_TEXT(static_cast<bool>(r), "no answer from the server");
    json j = json::parse(r->body, nullptr, false);
    CHECK_FALSE_TEXT(j.is_discarded(), ("not JSON: " + r->body).c_str());
    return j;
}

// An error answer: the status, and a JSON object whose "error" says something.
void check_error(const httplib::Result& r, int status, const std::string& says = {}) {
    CHECK_TRUE_TEXT(static_cast<bool>(r), "no answer from the server");
    const std::string what = std::to_string(r->status) + " " + r->body;
    CHECK_EQUAL_TEXT(status, r->status, what.c_str());
    const json j = body_of(r);
    CHECK_TRUE_TEXT(j.contains("error") && j["error"].is_string() && !j["error"].get<std::string>().empty(), what.c_str());
    if (!says.empty()) CHECK_TEXT(j["error"].get<std::string>().find(says) != std::string::npos, what.c_str());
}

// A path that tries to leave the library: httplib decodes %2F before routing, so such a path
// either matches no route (404) or reaches one as a malformed id (400); never a file.
void check_refused_path(const httplib::Result& r) {
    CHECK_TRUE_TEXT(static_cast<bool>(r), "no answer from the server");
    check_error(r, r->status == 404 ? 404 : 400);
    CHECK(r->body.find("root:") == std::string::npos);
}

httplib::Result post_json(httplib::Client& c, const std::string& path, const json& body) {
    return c.Post(path.c_str(), body.dump(), "application/json");
}

}  // namespace

TEST_GROUP(Serve){};

TEST(Serve, ThePageAndItsScriptComeFromTheBinary) {
    Served s;
    auto c = s.client();
    auto page = c.Get("/");
    CHECK_EQUAL(200, page->status);
    CHECK(page->body.find("<script src=\"/app.js\"") != std::string::npos);
    CHECK(page->get_header_value("Content-Type").rfind("text/html", 0) == 0);
    // Nothing loaded from elsewhere: the policy allows this origin only.
    CHECK(page->get_header_value("Content-Security-Policy").find("default-src 'self'") != std::string::npos);
    auto script = c.Get("/app.js");
    CHECK_EQUAL(200, script->status);
    CHECK(script->get_header_value("Content-Type").rfind("text/javascript", 0) == 0);
    CHECK(script->body.find("http://") == std::string::npos || script->body.find("http://www.w3.org/2000/svg") != std::string::npos);
    check_error(c.Get("/nothing.html"), 404);
}

TEST(Serve, TheLibraryListsEveryTakeWithItsFigures) {
    Served s;
    auto c = s.client();
    const json j = body_of(c.Get("/api/library"));
    CHECK_EQUAL(s.library, j["library"].get<std::string>());
    CHECK_EQUAL(2u, j["takes"].size());
    const json& t = j["takes"][0];
    CHECK_EQUAL(1, t["id"].get<int>());
    CHECK_EQUAL(std::string("take-000001"), t["name"].get<std::string>());
    CHECK_EQUAL(40, t["frames"].get<int>());
    DOUBLES_EQUAL(40.0 / 30, t["duration_s"].get<double>(), 1e-9);
    CHECK_EQUAL(10, t["segment"]["ts"].get<int>());
    CHECK_EQUAL(30, t["segment"]["te"].get<int>());
    CHECK_EQUAL(1, t["gestures"].get<int>());
    CHECK_TRUE(t["has_frames"].get<bool>());
    CHECK_FALSE(j["takes"][1]["has_frames"].get<bool>());
    // The fixture's bell peaks at frame 20: (80 + 800) / 256 px/frame.
    DOUBLES_EQUAL(880.0 / 256, t["peak_speed"].get<double>(), 1e-9);
    CHECK_EQUAL(40u, t["sparkline"].size());
}

TEST(Serve, TheTakeViewCarriesTheCurveTheFitAndTheEases) {
    Served s;
    auto c = s.client();
    const json j = body_of(c.Get("/api/takes/take-000001"));
    CHECK_EQUAL(40u, j["speed"].size());
    CHECK_EQUAL(40u, j["marker"].size());
    CHECK_EQUAL(20u, j["timing"].size());
    const json& curve = j["curve"];
    CHECK_EQUAL(20, curve["frames"].get<int>());
    CHECK_EQUAL(21u, curve["cumulative"].size());
    DOUBLES_EQUAL(1.0, curve["cumulative"].back().get<double>(), 1e-12);
    CHECK_TRUE(curve["fit"]["keys"].size() >= 2);
    CHECK_EQUAL(curve["fit"]["keys"].size() - 1, curve["fit"]["handles"].size());
    CHECK_TRUE(curve["named_eases"].size() >= 1);
    CHECK_EQUAL(101u, curve["named_eases"][0]["samples"].size());
    // The fixture's timing is flat: the nearest named ease is linear.
    CHECK_TEXT(curve["named_eases"][0]["name"].get<std::string>().find("linear") != std::string::npos,
               curve["named_eases"][0]["name"].dump().c_str());
    CHECK(body_of(c.Get("/api/takes/1"))["timing"] == j["timing"]);
}

TEST(Serve, AFrameIsTheTakesLumaAsStored) {
    Served s;
    auto c = s.client();
    auto r = c.Get("/api/takes/1/frames/5");
    CHECK_EQUAL(200, r->status);
    CHECK_EQUAL(std::string("64"), r->get_header_value("X-Width"));
    CHECK_EQUAL(std::string("48"), r->get_header_value("X-Height"));
    auto reader = easecam::media::Y4mReader::open(s.library + "/takes/take-000001/frames.y4m");
    CHECK(reader.ok());
    CHECK(reader->seek(5).ok());
    std::vector<uint8_t> luma(64 * 48);
    CHECK(reader->read_frame(luma).ok());
    CHECK_EQUAL(luma.size(), r->body.size());
    CHECK(std::equal(luma.begin(), luma.end(), reinterpret_cast<const uint8_t*>(r->body.data())));
    check_error(c.Get("/api/takes/1/frames/40"), 404, "frames 0..39");
    check_error(c.Get("/api/takes/1/frames/-1"), 400);
    check_error(c.Get("/api/takes/2/frames/0"), 404, "without its frames");
}

TEST(Serve, ACutRewritesTheTakeAsTheCommandLineDerivesIt) {
    Served s;
    auto c = s.client();
    // What `easecam curve 1 --ts 12 --te 28` derives from the stored take, before the cut.
    auto before = easecam::host::load_take(s.library + "/takes/take-000001");
    CHECK(before.ok());
    auto want = easecam::host::recompute_timing(*before, std::nullopt, easecam::host::FrameSpan{12, 28}, std::nullopt);
    CHECK(want.ok());
    const json j = body_of(post_json(c, "/api/takes/1/cut", {{"ts", 12}, {"te", 28}}));
    CHECK_EQUAL(10, j["before"]["ts"].get<int>());
    CHECK_EQUAL(12, j["segment"]["ts"].get<int>());
    CHECK_EQUAL(28, j["segment"]["te"].get<int>());
    // The library is the one source of truth: the stored take says so, and still verifies.
    auto stored = easecam::store::read_take_dir(s.library + "/takes/take-000001", easecam::store::Verify::kAll);
    CHECK_TRUE_TEXT(stored.ok(), stored.ok() ? "" : stored.error().message.c_str());
    CHECK_EQUAL(12, stored->document["segment"]["ts"].get<int>());
    CHECK_EQUAL(28, stored->document["segment"]["te"].get<int>());
    const std::vector<double> timing = stored->document["timing"].get<std::vector<double>>();
    CHECK_EQUAL(16u, timing.size());
    for (std::size_t i = 0; i < timing.size(); ++i) DOUBLES_EQUAL(want->p[i], timing[i], 0);
    // The fixture's speed rises over 12..20 then falls: no longer flat.
    CHECK(timing.front() < timing[8]);
    CHECK_EQUAL(16, body_of(c.Get("/api/takes/1"))["curve"]["frames"].get<int>());
}

TEST(Serve, ABadCutIsRefusedAndChangesNothing) {
    Served s;
    auto c = s.client();
    const std::string was = s.analysis(1);
    check_error(post_json(c, "/api/takes/1/cut", {{"ts", 30}, {"te", 10}}), 400, "te > ts");
    check_error(post_json(c, "/api/takes/1/cut", {{"ts", 0}, {"te", 41}}), 400, "inside the take's frames");
    check_error(post_json(c, "/api/takes/1/cut", {{"ts", "12"}, {"te", 28}}), 400, "'ts' is not a whole number");
    check_error(post_json(c, "/api/takes/1/cut", {{"te", 28}}), 400, "'ts' is missing");
    check_error(post_json(c, "/api/takes/1/cut", json::array({12, 28})), 400, "not a JSON object");
    check_error(c.Post("/api/takes/1/cut", "{ts: 12", "application/json"), 400, "not valid JSON");
    check_error(post_json(c, "/api/takes/1/cut", {{"ts", 1e12}, {"te", 28}}), 400);
    check_error(post_json(c, "/api/takes/9/cut", {{"ts", 12}, {"te", 28}}), 404, "has no take-000009");
    // A form another site's page could send (no JSON content type) is refused.
    check_error(c.Post("/api/takes/1/cut", "ts=12&te=28", "application/x-www-form-urlencoded"), 415);
    CHECK(s.analysis(1) == was);
}

TEST(Serve, PathsOutsideTheLibraryAndMalformedIdsAreRefused) {
    Served s;
    auto c = s.client();
    for (const char* path : {"/api/takes/take-00000x", "/api/takes/0", "/api/takes/4294967296", "/api/takes/-1",
                             "/api/takes/1e3", "/api/takes/..", "/api/takes/%2e%2e"})
        check_error(c.Get(path), 400, "is not a take id");
    check_refused_path(c.Get("/api/takes/..%2F..%2Fetc%2Fpasswd"));
    check_refused_path(c.Get("/api/takes/..%2F..%2Fetc/frames/0"));
    check_refused_path(c.Get("/api/takes/1/frames/..%2F..%2FSTORE"));
    for (const char* path : {"/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/api/../../etc/passwd", "/library/STORE",
                             "/api/takes/1/../../../../etc/passwd"}) {
        auto r = c.Get(path);
        CHECK_TRUE_TEXT(static_cast<bool>(r), path);
        CHECK_TEXT(r->status == 404 || r->status == 400, (std::string(path) + ": " + std::to_string(r->status)).c_str());
        CHECK_TEXT(r->body.find("root:") == std::string::npos, path);
    }
    check_error(c.Get("/api/takes/9"), 404, "has no take-000009");
    check_error(c.Get("/api/compare?ids=1"), 400, "two to four");
    check_error(c.Get("/api/compare?ids=1,../2"), 400, "is not a take id");
    check_error(c.Get("/api/live?since=x"), 400);
}

TEST(Serve, AnotherHostNameOrSiteIsRefused) {
    Served s;
    auto c = s.client();
    // A DNS-rebinding page reaches the port under its own name: the Host header tells.
    check_error(c.Get("/api/library", {{"Host", "evil.example:" + std::to_string(s.port)}}), 403);
    const std::string was = s.analysis(1);
    check_error(c.Post("/api/takes/1/cut", {{"Origin", "http://evil.example"}}, json{{"ts", 12}, {"te", 28}}.dump(),
                       "application/json"),
                403, "another site");
    check_error(c.Delete("/api/takes/1", {{"Origin", "http://evil.example"}}), 403);
    CHECK(s.analysis(1) == was);
    CHECK_EQUAL(200, c.Get("/api/library", {{"Host", "localhost:" + std::to_string(s.port)}})->status);
}

TEST(Serve, AnOversizedBodyIsRefused) {
    Served s;
    auto c = s.client();
    const std::string was = s.analysis(1);
    const std::string huge = "{\"ts\": 12, \"te\": 28, \"pad\": \"" + std::string(200 << 10, 'x') + "\"}";
    auto r = c.Post("/api/takes/1/cut", huge, "application/json");
    check_error(r, 413, "larger than");
    CHECK(s.analysis(1) == was);
}

TEST(Serve, OnlyLoopbackListens) {
    Served s;
    // /proc/net/tcp: local address 0100007F (127.0.0.1) on our port, listening (state 0A).
    std::ifstream in("/proc/net/tcp");
    char port_hex[8];
    std::snprintf(port_hex, sizeof port_hex, "%04X", s.port);
    bool loopback = false, other = false;
    for (std::string line; std::getline(in, line);) {
        std::istringstream words(line);
        std::string slot, local, remote, state;
        words >> slot >> local >> remote >> state;
        if (state != "0A" || local.size() < 13 || local.substr(9) != port_hex) continue;
        (local.substr(0, 8) == "0100007F" ? loopback : other) = true;
    }
    CHECK_TRUE(loopback);
    CHECK_FALSE(other);
    std::ifstream in6("/proc/net/tcp6");
    for (std::string line; std::getline(in6, line);) {
        std::istringstream words(line);
        std::string slot, local, remote, state;
        words >> slot >> local >> remote >> state;
        CHECK_FALSE_TEXT(state == "0A" && local.size() > 33 && local.substr(33) == port_hex, line.c_str());
    }
}

TEST(Serve, ASecondServerCannotShareThePort) {
    Served s;
    easecam::host::ServeOptions options;
    options.library = s.library;
    easecam::host::WebServer other(options);
    auto bound = other.bind(s.port);
    CHECK_FALSE(bound.ok());
    CHECK_TEXT(bound.error().message.find("cannot listen on 127.0.0.1:" + std::to_string(s.port)) != std::string::npos,
               bound.error().message.c_str());
    CHECK_FALSE(other.bind(70000).ok());
}

TEST(Serve, ConcurrentCutsAndReadsLeaveOneWholeTake) {
    Served s;
    std::atomic<int> ok{0}, bad{0};
    std::vector<std::thread> threads;
    for (int i = 0; i < 8; ++i)
        threads.emplace_back([&, i] {
            auto c = s.client();
            for (int k = 0; k < 4; ++k) {
                auto cut = post_json(c, "/api/takes/1/cut", {{"ts", 10 + i}, {"te", 30 - k}});
                auto view = c.Get("/api/takes/1");
                auto list = c.Get("/api/library");
                const bool fine = cut && cut->status == 200 && view && view->status == 200 && list && list->status == 200;
                (fine ? ok : bad) += 1;
            }
        });
    for (auto& t : threads) t.join();
    CHECK_EQUAL(0, bad.load());
    CHECK_EQUAL(32, ok.load());
    auto stored = easecam::store::read_take_dir(s.library + "/takes/take-000001", easecam::store::Verify::kAll);
    CHECK_TRUE_TEXT(stored.ok(), stored.ok() ? "" : stored.error().message.c_str());
    const json& seg = stored->document["segment"];
    CHECK_EQUAL(static_cast<std::size_t>(seg["te"].get<int>() - seg["ts"].get<int>()), stored->document["timing"].size());
    CHECK_FALSE(fs::exists(s.library + "/takes/take-000001/analysis.json.new"));
}

TEST(Serve, ALibraryInUseByAnotherProgramIsReportedAndKept) {
    Served s;
    auto c = s.client();
    const std::string was = s.analysis(1);
    auto holder = easecam::store::TakeStore::open(s.library);  // as `easecam pull` holds it
    CHECK(holder.ok());
    check_error(post_json(c, "/api/takes/1/cut", {{"ts", 12}, {"te", 28}}), 409, "in use by another process");
    check_error(c.Delete("/api/takes/1"), 409, "in use by another process");
    CHECK(s.analysis(1) == was);
    CHECK_EQUAL(2u, body_of(c.Get("/api/library"))["takes"].size());
}

TEST(Serve, DeleteRemovesTheTakeFromTheLibrary) {
    Served s;
    auto c = s.client();
    const json j = body_of(c.Delete("/api/takes/2"));
    CHECK_EQUAL(2, j["removed"].get<int>());
    CHECK_FALSE(fs::exists(s.library + "/takes/take-000002"));
    CHECK_EQUAL(1u, body_of(c.Get("/api/library"))["takes"].size());
    check_error(c.Delete("/api/takes/2"), 404);
    check_refused_path(c.Delete("/api/takes/..%2Ftakes"));
    check_refused_path(c.Delete("/api/takes/.."));
    CHECK(fs::exists(s.library + "/takes/take-000001/analysis.json"));
}

TEST(Serve, ExportIsTheCommandLinesFileAsADownload) {
    Served s;
    auto c = s.client();
    auto r = post_json(c, "/api/takes/1/export", {{"format", "gltf"}, {"from", "0,0,0"}, {"to", "1,2,3"}, {"fps", "24"}});
    CHECK_TRUE(static_cast<bool>(r));
    CHECK_EQUAL_TEXT(200, r->status, r->body.c_str());
    CHECK_EQUAL(std::string("attachment; filename=\"take-000001.gltf\""), r->get_header_value("Content-Disposition"));
    CHECK_EQUAL(std::string("model/gltf+json"), r->get_header_value("Content-Type"));
    // `easecam export 1 --format gltf --from 0,0,0 --to 1,2,3 --fps 24` renders the same bytes.
    auto take = easecam::host::load_take(s.library + "/takes/take-000001");
    CHECK(take.ok());
    easecam::host::ExportOptions o;
    o.format = "gltf";
    o.apply.from = "0,0,0";
    o.apply.to = "1,2,3";
    o.choices.fps = 24;
    auto want = easecam::host::render_take_export(*take, o);
    CHECK(want.ok());
    CHECK(want->bytes == r->body);
    const json warnings = json::parse(r->get_header_value("X-Easecam-Warnings"));
    CHECK_EQUAL(want->warnings.size(), warnings.size());
    check_error(post_json(c, "/api/takes/1/export", {{"format", "gltff"}, {"from", 0}, {"to", 1}}), 400, "did you mean 'gltf'");
    check_error(post_json(c, "/api/takes/1/export", {{"format", "csv"}, {"from", 0}, {"to", 1}, {"keys", "all"}}), 400, "--keys");
    check_error(post_json(c, "/api/takes/1/export", {{"format", "csv"}, {"from", 0}, {"to", 1}, {"fps", "0"}}), 400);
    check_error(post_json(c, "/api/takes/1/export", {{"format", "csv"}, {"from", 0}, {"to", 1}, {"frames", 2000000}}), 400,
                "limit");
    check_error(post_json(c, "/api/takes/1/export", {{"format", "csv"}, {"from", 0}, {"to", 1}, {"output", "/etc/x"}}), 400,
                "unknown export option 'output'");
    check_error(post_json(c, "/api/takes/1/export", {{"format", "csv"}}), 400, "'from' and 'to'");
    auto csv = post_json(c, "/api/takes/1/export", {{"format", "csv"}, {"from", 0}, {"to", 10}, {"frames", 5}});
    CHECK_EQUAL(200, csv->status);
    CHECK(csv->body.find("10") != std::string::npos);
    const json formats = body_of(c.Get("/api/formats"));
    CHECK_TRUE(formats.size() >= 13);
}

TEST(Serve, CompareGivesRBetweenEveryPair) {
    Served s;
    auto c = s.client();
    CHECK_EQUAL(200, post_json(c, "/api/takes/1/cut", {{"ts", 12}, {"te", 28}})->status);
    const json j = body_of(c.Get("/api/compare?ids=1,take-000002"));
    CHECK_EQUAL(2u, j["curves"].size());
    CHECK_EQUAL(1u, j["pairs"].size());
    // Take 2's curve is flat (a constant): r is undefined, and said so.
    CHECK_TRUE(j["pairs"][0]["r"].is_null());
    CHECK_TRUE(j["pairs"][0]["error"].is_string());
    CHECK_EQUAL(200, post_json(c, "/api/takes/2/cut", {{"ts", 12}, {"te", 28}})->status);
    const json k = body_of(c.Get("/api/compare?ids=1,2"));
    CHECK_TRUE(k["pairs"][0]["r"].is_number());
    CHECK(k["pairs"][0]["r"].get<double>() > 0.99);  // the same bell, seed aside
}

TEST(Serve, LiveWithoutAnApplianceSaysWhy) {
    Served s;
    auto c = s.client();
    CHECK_EQUAL(std::string("off"), body_of(c.Get("/api/live"))["state"].get<std::string>());
    check_error(post_json(c, "/api/live", {{"on", "yes"}}), 400);
    CHECK_EQUAL(200, post_json(c, "/api/live", {{"on", true}})->status);
    json j;
    for (int i = 0; i < 100; ++i) {
        j = body_of(c.Get("/api/live"));
        if (j["state"] == "error") break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    CHECK_EQUAL_TEXT(std::string("error"), j["state"].get<std::string>(), j.dump().c_str());
    CHECK_TEXT(j["error"].get<std::string>().find("no-appliance") != std::string::npos, j.dump().c_str());
    CHECK_TEXT(j["picture"].is_null(), j.dump().c_str());
    check_error(c.Get("/api/live/picture"), 404);  // no picture came: a clear error, not an empty image
    CHECK_EQUAL(200, post_json(c, "/api/live", {{"on", false}})->status);
}

// The live view against easecamd --sim playing a recording in real time: the session's newest
// LIVE_PICTURE comes as raw luma of the announced size, a box-filtered thumbnail of the
// 160 x 120 camera (53 x 40). About 3 s.
TEST(Serve, TheLiveViewShowsTheCamerasPicture) {
    ScratchDir dev("easecam-serve-live");
    const std::string frames = dev / "still.y4m", link = dev / "easecam.pty";
    const std::string synth = std::string(EASECAM_SYNTH_TOOL) + " -o " + frames + " --frames 150,1,1 >/dev/null 2>&1";
    CHECK_EQUAL(0, std::system(synth.c_str()));
    easecam::test::Child daemon({EASECAM_DAEMON, "--sim", "--realtime", "--frames", frames, "--link", link, "--store",
                                 dev / "store", "--stay"},
                                dev / "daemon.out", dev / "daemon.err");
    CHECK(daemon.started());
    for (int i = 0; i < 300 && !fs::exists(link); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    CHECK_TRUE_TEXT(fs::exists(link), "easecamd made no link");
    Served s(link);
    auto c = s.client();
    CHECK_EQUAL(200, post_json(c, "/api/live", {{"on", true}})->status);
    json j;
    for (int i = 0; i < 100; ++i) {
        j = body_of(c.Get("/api/live"));
        if (!j["picture"].is_null() || j["state"] == "error") break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    CHECK_TEXT(!j["picture"].is_null(), (j.dump() + slurp(dev / "daemon.err")).c_str());
    CHECK_EQUAL(53, j["picture"]["width"].get<int>());
    CHECK_EQUAL(40, j["picture"]["height"].get<int>());
    CHECK_TEXT(j["picture"]["take"].is_null(), j.dump().c_str());  // idle: no take
    auto r = c.Get("/api/live/picture");
    CHECK_TRUE(static_cast<bool>(r));
    CHECK_EQUAL_TEXT(200, r->status, r->body.c_str());
    CHECK_EQUAL(std::string("53"), r->get_header_value("X-Width"));
    CHECK_EQUAL(std::string("40"), r->get_header_value("X-Height"));
    CHECK_EQUAL(std::size_t(53 * 40), r->body.size());
    // not a blank: the synthetic scene has a bright hand on a darker background
    const auto [lo, hi] = std::minmax_element(r->body.begin(), r->body.end(),
                                              [](char a, char b) { return uint8_t(a) < uint8_t(b); });
    CHECK_TEXT(uint8_t(*hi) - uint8_t(*lo) > 40, "the live picture is flat");
    CHECK_EQUAL(200, post_json(c, "/api/live", {{"on", false}})->status);
}

// ---- the command line's twins -------------------------------------------------------------

TEST(Serve, CutOnTheCommandLineIsTheSameChange) {
    ScratchDir dir("easecam-cut");
    const std::string library = dir / "library";
    {
        auto store = easecam::store::TakeStore::open(library);
        CHECK(store.ok());
        easecam::test::make_fixture_take(*store, {});
    }
    auto r = easecam::test::run_process({EASECAM_BINARY, "cut", "1", "-L", library, "--ts", "12", "--te", "28", "--json"});
    CHECK_EQUAL_TEXT(0, r.exit_code, r.err.c_str());
    const json j = json::parse(r.out);
    CHECK_EQUAL(12, j["segment"]["ts"].get<int>());
    CHECK_EQUAL(16u, j["timing"].size());
    auto stored = easecam::store::read_take_dir(library + "/takes/take-000001", easecam::store::Verify::kAll);
    CHECK(stored.ok());
    CHECK(j["timing"] == stored->document["timing"]);
    // A folder path of the store does the same; bad segments and non-takes are refused (exit 2).
    const std::string was = slurp(library + "/takes/take-000001/analysis.json");
    r = easecam::test::run_process({EASECAM_BINARY, "cut", library + "/takes/take-000001/", "--ts", "30", "--te", "10"});
    CHECK_EQUAL(2, r.exit_code);
    CHECK(r.err.find("easecam cut: segment 30..10") != std::string::npos);
    easecam::test::spit(dir / "a.json", slurp(library + "/takes/take-000001/analysis.json"));
    r = easecam::test::run_process({EASECAM_BINARY, "cut", dir / "a.json", "--ts", "12", "--te", "20"});
    CHECK_EQUAL(2, r.exit_code);
    CHECK(r.err.find("is not a take of a library or take store") != std::string::npos);
    r = easecam::test::run_process({EASECAM_BINARY, "cut", "5", "-L", library, "--ts", "12", "--te", "20"});
    CHECK_EQUAL(2, r.exit_code);
    CHECK(slurp(library + "/takes/take-000001/analysis.json") == was);
    r = easecam::test::run_process({EASECAM_BINARY, "cut", "1", "-L", library, "--ts", "14", "--te", "26"});
    CHECK_EQUAL_TEXT(0, r.exit_code, r.err.c_str());
    CHECK(r.out.find("take-000001: segment 12..28 -> 14..26 (12 frames)") != std::string::npos);
}

TEST(Serve, RmLocalRemovesTheLibrarysCopy) {
    ScratchDir dir("easecam-rm-local");
    const std::string library = dir / "library";
    {
        auto store = easecam::store::TakeStore::open(library);
        CHECK(store.ok());
        easecam::test::make_fixture_take(*store, {});
        easecam::test::make_fixture_take(*store, {});
    }
    auto r = easecam::test::run_process({EASECAM_BINARY, "rm", "--local", "take-000002", "-L", library});
    CHECK_EQUAL_TEXT(0, r.exit_code, r.err.c_str());
    CHECK(r.out.find("deleted take-000002 from the library") != std::string::npos);
    CHECK_FALSE(fs::exists(library + "/takes/take-000002"));
    CHECK(fs::exists(library + "/takes/take-000001"));
    r = easecam::test::run_process({EASECAM_BINARY, "rm", "--local", "2", "-L", library});
    CHECK_EQUAL(2, r.exit_code);
    CHECK(r.err.find("has no take-000002") != std::string::npos);
    r = easecam::test::run_process({EASECAM_BINARY, "rm", "--local", "--force", "1", "-L", library});
    CHECK_EQUAL(2, r.exit_code);
    CHECK(fs::exists(library + "/takes/take-000001"));
}
