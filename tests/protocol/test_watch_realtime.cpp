// `easecam watch` against a recording played in real time: easecamd --sim --realtime paces the
// synthetic gesture at its 30 frames/s, a scripted button records one take of it, and the real
// `easecam watch --json` shows it live. The updates must come at the frame rate, one per
// analysed frame with none lost, and say what the device stored afterwards: the same speed per
// frame (live engine and stored analysis run the same engine on the same frames when the marker
// is given), the marker on the hand, moving with it. About 7 s of wall clock. Then a
// configuration change in the middle of a take is refused (busy): about 3 s.
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/process.h"
#include "support/scratch_dir.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::test;

namespace {

std::vector<nlohmann::json> json_lines(const std::string& text) {
    std::vector<nlohmann::json> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line))
        if (!line.empty()) out.push_back(nlohmann::json::parse(line));
    return out;
}

}  // namespace

TEST_GROUP(WatchRealtime){};

TEST(WatchRealtime, UpdatesComeAtTheFrameRateAndMatchTheStoredTake) {
    const double scale = EASECAM_TEST_TIME_SCALE;
    if (scale > 1) {
        UT_PRINT("SKIPPED: real-time pacing is not meaningful under an emulator");
        TEST_EXIT;
    }
#ifdef EASECAM_SANITIZED
    // The sanitizers slow easecamd's per-frame analysis several times: it cannot keep 30
    // frames/s, which is what this test measures. The native run covers it.
    UT_PRINT("SKIPPED: real-time pacing is not meaningful under the sanitizers");
    TEST_EXIT;
#endif
    ScratchDir dir("easecam-watch");
    // 75 still frames, a 45-frame move of 60 px to the right, 45 still: 5.5 s at 30 frames/s.
    const std::string frames = dir / "gesture.y4m";
    const std::string synth = std::string(EASECAM_SYNTH_TOOL) + " -o " + frames +
                              " --frames 75,45,45 --start-x 50 --start-y 60 --dx 60 >/dev/null 2>&1";
    CHECK_EQUAL(0, std::system(synth.c_str()));
    // start on the release at 1.5 s, stop at 5 s (video frames 46 .. 150: take frames 0 .. ~104)
    spit(dir / "take.btn", "f45 press\nf46 release\nf150 press\nf151 release\n");
    const std::string link = dir / "easecam.pty", store_dir = dir / "device-store";
    Child daemon({EASECAM_DAEMON, "--sim", "--realtime", "--frames", frames, "--button", dir / "take.btn", "--link",
                  link, "--store", store_dir, "--stay", "--set", "analysis.marker=50,60"},
                 dir / "daemon.out", dir / "daemon.err");
    CHECK(daemon.started());
    CHECK_TRUE_TEXT(wait_for_path(link, 3000), "easecamd made no link");

    const auto t0 = std::chrono::steady_clock::now();
    auto watch = run_command({EASECAM_HOST_TOOL, "watch", "--json", "--port", link, "--seconds", "6"}, dir.path(),
                             20000);
    const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK_EQUAL_TEXT(0, watch.status, (watch.err + slurp(dir / "daemon.err")).c_str());
    CHECK_TRUE_TEXT(took_s < 8, "watch --seconds 6 ran much longer");
    // no update was lost on the (clean) link
    CHECK_TRUE_TEXT(watch.err.find("lost") == std::string::npos, watch.err.c_str());

    const auto events = json_lines(watch.out);
    std::vector<nlohmann::json> live;  // one per analysed frame of the take (heartbeats repeat a frame)
    for (const auto& e : events)
        if (e["state"] == "recording" && !e["speed"].is_null() &&
            (live.empty() || e["frame"].get<int>() != live.back()["frame"].get<int>()))
            live.push_back(e);
    // ~100 frames; a loaded machine (the tests run two at a time on shared cores) can make the
    // recorded camera drop some, as a real one would when the device falls behind
    CHECK_TRUE_TEXT(live.size() >= 60, ("only " + std::to_string(live.size()) + " live frames:\n" + watch.out).c_str());
    // consecutive frames of one take, none skipped
    for (std::size_t i = 1; i < live.size(); ++i) {
        CHECK_EQUAL(live[0]["take"].get<int>(), live[i]["take"].get<int>());
        CHECK_EQUAL(live[i - 1]["frame"].get<int>() + 1, live[i]["frame"].get<int>());
    }
    // at the frame rate: 30 a second over the take, and no long gaps
    const double span_s = live.back()["t_s"].get<double>() - live.front()["t_s"].get<double>();
    const double rate = static_cast<double>(live.size() - 1) / span_s;
    std::vector<double> gaps;
    for (std::size_t i = 1; i < live.size(); ++i)
        gaps.push_back(live[i]["t_s"].get<double>() - live[i - 1]["t_s"].get<double>());
    std::sort(gaps.begin(), gaps.end());
    const double median_gap = gaps[gaps.size() / 2];
    char line[160];
    std::snprintf(line, sizeof line, "watch: %zu live frames at %.1f per second, median gap %.1f ms, longest %.0f ms",
                  live.size(), rate, median_gap * 1000, gaps.back() * 1000);
    UT_PRINT(line);
    CHECK_TRUE_TEXT(rate > 20 && rate < 36, line);
    CHECK_TRUE_TEXT(median_gap > 0.020 && median_gap < 0.050, line);
    // the states around the take: idle before, analysing or idle after
    CHECK(events.front()["state"] == "idle");
    CHECK(events.back()["state"] != "recording");

    // content: the marker is placed from the start and follows the hand to the right
    for (const auto& e : live) {
        CHECK_TRUE_TEXT(e["marker"].is_object(), e.dump().c_str());
        const double r = e["reliable"].get<double>();
        CHECK(r >= 0 && r <= 1);
    }
    const double x_first = live.front()["marker"]["x"].get<double>();
    const double x_last = live.back()["marker"]["x"].get<double>();
    std::snprintf(line, sizeof line, "marker x %.1f -> %.1f (the hand moves 60 px)", x_first, x_last);
    UT_PRINT(line);
    CHECK_TRUE_TEXT(std::fabs(x_first - 50) < 3 && x_last - x_first > 40, line);

    // the same speeds the device stored for the take, frame by frame
    const std::string lib = dir / "library";
    for (int i = 0; i < 100; ++i) {  // the analysis ends within a moment of the take
        auto info = run_command({EASECAM_HOST_TOOL, "info", "--json", "--port", link}, dir.path(), 10000);
        if (info.status == 0 && nlohmann::json::parse(info.out)["takes"] == 1 &&
            nlohmann::json::parse(info.out)["state"] == "idle")
            break;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    auto pull = run_command({EASECAM_HOST_TOOL, "pull", "--port", link, "-o", lib}, dir.path(), 20000);
    CHECK_EQUAL_TEXT(0, pull.status, pull.err.c_str());
    const std::string take = "take-" + std::string(6 - std::to_string(live[0]["take"].get<int>()).size(), '0') +
                             std::to_string(live[0]["take"].get<int>());
    const auto doc = nlohmann::json::parse(slurp(lib + "/takes/" + take + "/analysis.json"));
    const auto& speed = doc.at("speed");
    int compared = 0;
    for (const auto& e : live) {
        const int t = e["frame"].get<int>();
        if (t >= static_cast<int>(speed.size()) || speed[t].is_null()) continue;
        if (std::fabs(speed[t].get<double>() - e["speed"].get<double>()) > 1.0 / 256)
            FAIL(("frame " + std::to_string(t) + ": live speed " + e["speed"].dump() + ", stored " + speed[t].dump())
                     .c_str());
        ++compared;
    }
    CHECK(compared >= 60);
}

// One host at a time on the link: a take started from the host, a change asked while it records
// (refused, busy), the take stopped, and the same change accepted once it is stored.
TEST(WatchRealtime, ConfigurationChangesWaitUntilTheTakeIsStored) {
    if (EASECAM_TEST_TIME_SCALE > 1) {
        UT_PRINT("SKIPPED: real-time pacing is not meaningful under an emulator");
        TEST_EXIT;
    }
    ScratchDir dir("easecam-busy");
    const std::string frames = dir / "gesture.y4m";
    const std::string synth = std::string(EASECAM_SYNTH_TOOL) + " -o " + frames + " --frames 60,30,30 >/dev/null 2>&1";
    CHECK_EQUAL(0, std::system(synth.c_str()));
    const std::string link = dir / "easecam.pty";
    Child daemon({EASECAM_DAEMON, "--sim", "--realtime", "--frames", frames, "--link", link, "--store",
                  dir / "device-store", "--stay"},
                 dir / "daemon.out", dir / "daemon.err");
    (void)wait_for_path(link, 3000);  // the commands below say so if it never came
    const auto tool = [&](std::vector<std::string> args) {
        args.insert(args.begin(), EASECAM_HOST_TOOL);
        args.push_back("--port");
        args.push_back(link);
        return run_command(args, dir.path(), 10000);
    };
    auto start = tool({"record", "start"});
    CHECK_EQUAL_TEXT(0, start.status, (start.err + slurp(dir / "daemon.err")).c_str());
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    auto busy = tool({"config", "set", "take.max_seconds", "20"});
    CHECK_EQUAL_TEXT(1, busy.status, (busy.out + busy.err).c_str());
    STRCMP_CONTAINS("a take is being recorded; change the configuration once it is stored", busy.err.c_str());
    auto stop = tool({"record", "stop"});
    CHECK_EQUAL_TEXT(0, stop.status, stop.err.c_str());
    RunResult later;
    for (int i = 0; i < 50; ++i) {  // analysing: busy a moment longer
        later = tool({"config", "set", "take.max_seconds", "20"});
        if (later.status == 0) break;
        STRCMP_CONTAINS("a take is being analysed", later.err.c_str());
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    CHECK_EQUAL_TEXT(0, later.status, later.err.c_str());
    STRCMP_CONTAINS("take.max_seconds = 20", later.out.c_str());
}
