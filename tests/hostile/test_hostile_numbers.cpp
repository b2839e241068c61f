// Hostile tests (label hostile): the numbers the host tool is given. Curve sizes no animation
// package holds (docs/reliability.md; `export --fps 1e9` used 7.9 GB, `--fps 1e10` wrapped to 2
// keys), markers that wrapped around (defect 9), and the parsing defects of 14 (--fps nan,
// NTSC rates, CRLF Y4M headers, a corrupt FRAME line's exit code).
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hostile/hostile_support.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::test;
using namespace easecam::test::hostile;

TEST_GROUP(HostileNumbers) {
    std::unique_ptr<ScratchDir> dir;
    void setup() override { dir = std::make_unique<ScratchDir>("easecam-hostile-num"); }
    void teardown() override { dir.reset(); }
};

// Defect 6: sizes no animation package holds, each refused with the limit named.
TEST(HostileNumbers, CurveSizesAboveTheLimitsAreRefusedNamingTheLimit) {
    const std::string curve = write_small_curve(*dir);
    struct Case {
        std::vector<std::string> args;
        const char* message;
    };
    const std::vector<Case> cases = {
        {{"export", curve, "--format", "csv", "--from", "0", "--to", "1", "--fps", "1e9", "-o", "-"}, "limit of 1000 fps"},
        {{"curve", curve, "--frames", "2000000000"}, "limit of 1000000 frames"},
        {{"curve", curve, "--frames", "2147483647"}, "limit of 1000000 frames"},
        {{"curve", curve, "--fps", "1e12"}, "limit of 1000 fps"},
        {{"export", curve, "--format", "csv", "--from", "0", "--to", "1", "--fps", "1e10", "-o", "-"}, "limit of 1000 fps"},
        {{"export", curve, "--format", "usda", "--from", "0", "--to", "1", "--start", "2147483647", "-o", "-"},
         "32-bit frame numbers"},
        {{"export", curve, "--format", "csv", "--from", "-1e308", "--to", "1e308", "-o", "-"}, "limit of +-1e15"},
        // the take's length at a rate far above its own
        {{"curve", curve, "--fps", "1000", "--retime", "resample"}, ""},
    };
    for (const Case& c : cases) {
        auto r = run_limited(c.args, dir->path());
        std::string what;
        for (const auto& a : c.args) what += a + " ";
        if (*c.message == '\0') {  // within the limits: works
            CHECK_EQUAL_TEXT(0, r.status, (what + r.err).c_str());
            continue;
        }
        CHECK_EQUAL_TEXT(2, r.status, (what + r.err).c_str());
        STRCMP_CONTAINS_TEXT(c.message, r.err.c_str(), what.c_str());
        CHECK_FALSE_TEXT(r.out.find("inf") != std::string::npos, what.c_str());
    }
    // The longest allowed curve is derived and written.
    auto longest = run_limited({"export", curve, "--frames", "1000000", "--format", "csv", "--from", "0", "--to", "1",
                                "-o", *dir / "long.csv"},
                               dir->path());
    CHECK_EQUAL_TEXT(0, longest.status, longest.err.c_str());
}

// Defect 14: --fps nan said "the curve has no frame rate"; NTSC's 30000/1001 was refused.
TEST(HostileNumbers, FrameRatesAreNumbersOrRatios) {
    const std::string curve = write_small_curve(*dir);
    auto nan = run_limited({"curve", curve, "--fps", "nan"}, dir->path());
    CHECK_EQUAL(2, nan.status);
    STRCMP_CONTAINS("'nan' is not a number", nan.err.c_str());
    auto ntsc = run_limited({"curve", curve, "--fps", "30000/1001", "--frames", "3"}, dir->path());
    CHECK_EQUAL_TEXT(0, ntsc.status, ntsc.err.c_str());
    STRCMP_CONTAINS("at 29.97 fps", ntsc.out.c_str());
    auto zero_den = run_limited({"curve", curve, "--fps", "30000/0"}, dir->path());
    CHECK_EQUAL(2, zero_den.status);
    STRCMP_CONTAINS("positive, finite frame rate", zero_den.err.c_str());
}

// Defect 9: a marker past 2^23 pixels wrapped around in the fixed-point conversion
// (16777296,60 became 80,60; 1e30,1e30 became 0,0) and was used.
TEST(HostileNumbers, AMarkerOutsideTheFrameIsRefused) {
    const std::string video = *dir / "g.y4m";
    make_gesture_video(video, "10,20,10");
    for (const char* marker : {"16777296,60", "1e30,1e30", "160,60", "-1,5"}) {
        auto r = run_limited({"extract", video, "--marker", marker}, dir->path());
        CHECK_EQUAL_TEXT(2, r.status, (std::string(marker) + ": " + r.err).c_str());
        STRCMP_CONTAINS_TEXT("is outside the 160x120 frame", r.err.c_str(), marker);
    }
    auto inside = run_limited({"extract", video, "--marker", "80,60"}, dir->path());
    CHECK_EQUAL_TEXT(0, inside.status, inside.err.c_str());
}

// An analysis.json whose speeds or markers no camera can give (1e300 px/frame wrapped around in
// the fixed-point conversion when gestures were found again) is refused with the value named.
TEST(HostileNumbers, SpeedsAndMarkersNoCameraGivesAreRefused) {
    const std::string video = *dir / "g.y4m";
    make_gesture_video(video, "10,20,10");
    auto extracted = run_limited({"extract", video, "--json"}, dir->path());
    CHECK_EQUAL_TEXT(0, extracted.status, extracted.err.c_str());
    struct Case {
        const char* key;
        nlohmann::json value;
        const char* message;
    };
    const std::vector<Case> cases = {
        {"speed", 1e300, "speed[12] is neither a speed in 0..65536 px/frame nor null"},
        {"speed", -1.0, "speed[12] is neither a speed in 0..65536 px/frame nor null"},
        {"marker", nlohmann::json::array({1e300, 0.0}), "marker[12] is not [x, y] within +-65536 px"},
    };
    for (const Case& c : cases) {
        nlohmann::json j = nlohmann::json::parse(extracted.out);
        j[c.key][12] = c.value;
        const std::string file = *dir / "bad.json";
        std::ofstream(file) << j.dump();
        auto r = run_limited({"curve", file, "--gesture", "1"}, dir->path());
        CHECK_EQUAL_TEXT(2, r.status, r.err.c_str());
        STRCMP_CONTAINS_TEXT(c.message, r.err.c_str(), c.key);
    }
}

// Defect 14: a header saved with CR LF said "unsupported colour space Cmono\r".
TEST(HostileNumbers, AY4mHeaderEndingInCrLfIsRead) {
    const std::string video = *dir / "g.y4m", crlf = *dir / "crlf.y4m";
    make_gesture_video(video, "10,20,10");
    const std::string bytes = slurp(video);
    const std::size_t header_end = bytes.find('\n');
    spit(crlf, bytes.substr(0, header_end) + '\r' + bytes.substr(header_end));
    auto plain = run_limited({"extract", video, "--json"}, dir->path());
    auto r = run_limited({"extract", crlf, "--json"}, dir->path());
    CHECK_EQUAL_TEXT(0, r.status, r.err.c_str());
    STRCMP_EQUAL(plain.out.c_str(), r.out.c_str());
}

// Defect 14: a corrupt FRAME line is bad input (exit 2), like every other malformed file; it
// exited 1, the code of a failure on the system's side.
TEST(HostileNumbers, ACorruptFrameLineIsBadInput) {
    const std::string video = *dir / "g.y4m", bad = *dir / "bad.y4m";
    make_gesture_video(video, "10,20,10");
    std::string bytes = slurp(video);
    const std::size_t second = bytes.find("FRAME", bytes.find("FRAME") + 5);
    CHECK(second != std::string::npos);
    bytes[second + 3] = 'X';  // "FRAXE"
    spit(bad, bytes);
    auto r = run_limited({"extract", bad}, dir->path());
    CHECK_EQUAL_TEXT(2, r.status, r.err.c_str());
    STRCMP_CONTAINS("does not start with a FRAME line", r.err.c_str());
}
