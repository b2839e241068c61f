// The Blender add-on (host_tool/blender/; docs/exports.md) in headless Blender: installed from the zip
// the build makes, "Apply easecam timing" run on a keyed shot (tests/interop/blender_addon.py),
// and what Blender then plays on every frame compared with `easecam apply` for the same keys.
// Without Blender the test prints "SKIPPED: ..." and stops (scripts/install-deps.sh
// --with-interop installs it).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "support/gesture_y4m.h"
#include "support/scratch_dir.h"
#include "support/subprocess.h"

#include <CppUTest/TestHarness.h>

namespace fs = std::filesystem;
using nlohmann::json;
using easecam::test::run_process;
using easecam::test::ScratchDir;

namespace {

const std::string kTake = EASECAM_SOURCE_DIR "/tests/host/fixtures/take-0007";
constexpr double kFps = 24;
constexpr double kFitTolerance = 0.001;  // the operator's default, as `easecam apply --keys fit`

std::string find_blender() {
    const char* path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "/usr/bin:/bin");
    for (std::string d; std::getline(dirs, d, ':');) {
        const fs::path p = fs::path(d) / "blender";
        std::error_code ec;
        if (fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0) return p.string();
    }
    return {};
}

// A selected pair of keys in blender_addon.py's shot: the channel, its frames and values.
struct Span {
    std::string channel;
    int f0, f1;
    double v0, v1;
    int frames() const { return f1 - f0; }
    double range() const { return std::abs(v1 - v0); }
};
const std::vector<Span> kSpans{
    {"location[0]", 1010, 1040, 5.0, 9.0},
    {"[\"dial\"][0]", 1010, 1040, 0.0, 10.0},
    {"rotation_euler[2]", 1020, 1032, 0.0, 1.5},
};

// `easecam apply` for one span: every frame's value (baked CSV), and the fitted keys' scene frames
// and values (--keys fit JSON).
struct Expected {
    std::map<int, double> value;
    std::vector<std::pair<double, double>> fit_keys;
};

Expected easecam_apply(const std::string& take, const Span& s) {
    const std::vector<std::string> common{EASECAM_BINARY, "apply", take, "--from", std::to_string(s.v0),
                                          "--to", std::to_string(s.v1), "--start", std::to_string(s.f0),
                                          "--frames", std::to_string(s.frames()), "--fps", "24"};
    Expected e;
    const auto baked = run_process(common);
    CHECK_EQUAL_TEXT(0, baked.exit_code, baked.err.c_str());
    std::stringstream rows(baked.out);
    std::string line;
    std::getline(rows, line);
    STRCMP_EQUAL("frame,seconds,P,x", line.c_str());
    while (std::getline(rows, line)) {
        int frame = 0;
        double seconds = 0, p = 0, x = 0;
        CHECK_EQUAL_TEXT(4, std::sscanf(line.c_str(), "%d,%lf,%lf,%lf", &frame, &seconds, &p, &x), line.c_str());
        e.value[frame] = x;
    }
    CHECK_EQUAL(s.frames() + 1, static_cast<int>(e.value.size()));
    auto fit_args = common;
    for (const char* a : {"--keys", "fit", "--tolerance", "0.001"}) fit_args.emplace_back(a);
    const auto fitted = run_process(fit_args);
    CHECK_EQUAL_TEXT(0, fitted.exit_code, fitted.err.c_str());
    const json doc = json::parse(fitted.out);
    for (const json& k : doc["fit"]["keys"])
        e.fit_keys.emplace_back(k["frame"].get<double>(), k["values"][0].get<double>());
    return e;
}

std::string where(const std::string& run, const std::string& channel, const std::string& what) {
    return run + " " + channel + ": " + what;
}

// Same key: frame, value, interpolation, easing, handle types and positions (not selection).
void check_same_key(const json& want, const json& got, const std::string& what) {
    const std::string text = what + ": want " + want.dump() + ", got " + got.dump();
    for (int i : {0, 1, 5, 6, 8, 9}) DOUBLES_EQUAL_TEXT(want[i].get<double>(), got[i].get<double>(), 1e-5, text.c_str());
    for (int i : {2, 3, 4, 7}) CHECK_EQUAL_TEXT(want[i].get<std::string>(), got[i].get<std::string>(), text.c_str());
}

const Span* span_of(const std::string& channel) {
    for (const Span& s : kSpans)
        if (s.channel == channel) return &s;
    return nullptr;
}

bool blender_missing(std::string& blender) {
    blender = find_blender();
    if (!blender.empty()) return false;
    const char* why = "SKIPPED: blender not found (Debian package blender; scripts/install-deps.sh --with-interop)";
    UT_PRINT(why);
    std::printf("\n%s\n", why);
    return true;
}

std::vector<int> shot_frames() {
    std::vector<int> frames;
    for (int f = 995; f <= 1105; ++f) frames.push_back(f);
    return frames;
}

// One Blender run of blender_addon.py over `runs` with Blender's user folders in `dir` (the
// add-on is installed there, not in $HOME); `env` adds VAR=value settings. The results, with
// Blender's standard output as "stdout".
json run_blender(const std::string& blender, const ScratchDir& dir, const json& runs,
                 const std::vector<std::string>& env = {}) {
    const std::string manifest = dir / "manifest.json", results = dir / "results.json";
    std::ofstream(manifest) << json{{"zip", EASECAM_BLENDER_ADDON_ZIP}, {"easecam", EASECAM_BINARY},
                                    {"frames", shot_frames()}, {"runs", runs}}.dump(1);
    std::vector<std::string> argv{"/usr/bin/env", "BLENDER_USER_SCRIPTS=" + (dir / "scripts"),
                                  "BLENDER_USER_CONFIG=" + (dir / "config")};
    argv.insert(argv.end(), env.begin(), env.end());
    for (const std::string& a : {blender, std::string("-b"), std::string("--factory-startup"),
                                 std::string("--python-exit-code"), std::string("1"), std::string("--python"),
                                 std::string(EASECAM_SOURCE_DIR "/tests/interop/blender_addon.py"), std::string("--"),
                                 manifest, results})
        argv.push_back(a);
    const auto r = run_process(argv, 300);
    CHECK_EQUAL_TEXT(0, r.exit_code, (r.out + r.err).c_str());
    json res = json::parse(easecam::test::slurp(results));
    res["stdout"] = r.out;  // the operators' INFO reports
    UT_PRINT(("Blender " + res["blender"].get<std::string>()).c_str());
    CHECK_EQUAL(2u, res["menus"].size());  // the Graph Editor's and the Dope Sheet's Key menu
    return res;
}

// A run that worked: inside each span easecam apply's values (and with `bezier` its fitted keys),
// outside it everything as before, also after a later update of the handles. The `untouched`
// channels (locked ones) stay as they were, spans and all.
void check_retimed(const std::string& id, const json& got, const std::map<std::string, Expected>& want, bool bezier,
                   const std::set<std::string>& untouched = {}) {
    CHECK_TEXT(got["error"].is_null(), (id + ": " + got["error"].dump()).c_str());
    CHECK_TEXT(got["result"] == json::array({"FINISHED"}), (id + ": " + got["result"].dump()).c_str());
    const std::vector<int> frames = shot_frames();
    for (const auto& [channel, keys_before] : got["before"]["fcurves"].items()) {
        const json& keys_after = got["after"]["fcurves"][channel];
        const Span* s = untouched.count(channel) ? nullptr : span_of(channel);
        // Keys outside the span exactly as they were; the span's ends keep their frame, value
        // and outer side (left of the first, right of the last).
        std::vector<json> outside_before, outside_after;
        for (const json* list : {&keys_before, &keys_after})
            for (const json& k : *list) {
                const double f = k[0].get<double>();
                if (s && f > s->f0 && f < s->f1) continue;
                (list == &keys_before ? outside_before : outside_after).push_back(k);
            }
        CHECK_EQUAL_TEXT(outside_before.size(), outside_after.size(), where(id, channel, "keys outside").c_str());
        for (std::size_t i = 0; i < outside_before.size() && i < outside_after.size(); ++i) {
            const json& b = outside_before[i];
            const json& a = outside_after[i];
            const double f = b[0].get<double>();
            const std::string what = where(id, channel, "key at " + b[0].dump() + ": " + b.dump() + " -> " + a.dump());
            if (!s || (f != s->f0 && f != s->f1)) {
                check_same_key(b, a, what);
                continue;
            }
            DOUBLES_EQUAL_TEXT(b[0].get<double>(), a[0].get<double>(), 1e-9, what.c_str());
            DOUBLES_EQUAL_TEXT(b[1].get<double>(), a[1].get<double>(), 1e-9, what.c_str());
            const int x = f == s->f0 ? 5 : 8;  // the outer handle
            DOUBLES_EQUAL_TEXT(b[x].get<double>(), a[x].get<double>(), 1e-5, what.c_str());
            DOUBLES_EQUAL_TEXT(b[x + 1].get<double>(), a[x + 1].get<double>(), 1e-5, what.c_str());
        }
        // Inside: one key a frame (baked) or easecam's fitted keys, unselected.
        const Expected* e = s ? &want.at(channel) : nullptr;
        std::vector<json> inside;
        for (const json& k : keys_after)
            if (s && k[0].get<double>() > s->f0 && k[0].get<double>() < s->f1) inside.push_back(k);
        const std::size_t expected_inside =
            !s ? 0 : bezier ? e->fit_keys.size() - 2 : static_cast<std::size_t>(s->frames() - 1);
        CHECK_EQUAL_TEXT(expected_inside, inside.size(), where(id, channel, "keys inside").c_str());
        for (std::size_t i = 0; i < inside.size(); ++i) {
            CHECK_FALSE_TEXT(inside[i][10].get<bool>(), where(id, channel, "new key selected").c_str());
            if (bezier && i + 1 < e->fit_keys.size()) {
                DOUBLES_EQUAL_TEXT(e->fit_keys[i + 1].first, inside[i][0].get<double>(), 1e-6,
                                   where(id, channel, "fitted key frame").c_str());
                DOUBLES_EQUAL_TEXT(e->fit_keys[i + 1].second, inside[i][1].get<double>(), 1e-5 * s->range(),
                                   where(id, channel, "fitted key value").c_str());
            }
        }
        // Every frame: easecam apply's value inside the span (baked: within 1e-5 of the move,
        // Blender keeps floats; Bezier: within the fit tolerance plus that), as before outside.
        const json& vb = got["before"]["values"][channel];
        const json& va = got["after"]["values"][channel];
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const int f = frames[i];
            const std::string what = where(id, channel, "frame " + std::to_string(f));
            if (s && f >= s->f0 && f <= s->f1) {
                const double tol = (bezier ? kFitTolerance + 1e-5 : 1e-5) * s->range();
                DOUBLES_EQUAL_TEXT(e->value.at(f), va[i].get<double>(), tol, what.c_str());
            } else {
                DOUBLES_EQUAL_TEXT(vb[i].get<double>(), va[i].get<double>(), 1e-6, what.c_str());
            }
        }
    }
}

}  // namespace

TEST_GROUP(BlenderAddon){};

// A shot with keys on several channels; the operator retimes the
// selected pairs (baked and Bezier) to what `easecam apply` computes for the same keys, and
// nothing else moves.
TEST(BlenderAddon, RetimesTheSelectedPairsToEasecamApplyAndNothingElse) {
    std::string blender;
    if (blender_missing(blender)) TEST_EXIT;
    ScratchDir dir("easecam-blender-addon");
    const json runs = json::array({
        {{"id", "baked"}, {"take", kTake}, {"mode", "BAKED"}},
        // Two selected objects sharing the action: each F-curve is retimed once.
        {{"id", "shared_action"}, {"take", kTake}, {"mode", "BAKED"}, {"twin", true}},
        // A locked channel is left alone, the others are retimed.
        {{"id", "locked"}, {"take", kTake}, {"mode", "BAKED"}, {"lock", {"rotation_euler[2]"}}},
        {{"id", "bezier"}, {"take", kTake}, {"mode", "BEZIER"}, {"tolerance", kFitTolerance}},
        // The same spans retimed again (ends selected, the first run's in-betweens not): replaced.
        {{"id", "rerun"}, {"take", kTake}, {"mode", "BAKED"}, {"then", {{"mode", "BEZIER"}}}},
        // Failures change nothing and say why.
        {{"id", "unknown_take"}, {"take", "take-999999"}, {"mode", "BAKED"}},
        {{"id", "no_take"}, {"take", "  "}, {"mode", "BAKED"}},
        {{"id", "no_program"}, {"take", kTake}, {"mode", "BAKED"}, {"easecam", dir / "no-such-easecam"}},
    });
    const json res = run_blender(blender, dir, runs);
    std::map<std::string, Expected> want;
    for (const Span& s : kSpans) want[s.channel] = easecam_apply(kTake, s);
    check_retimed("baked", res.at("baked"), want, false);
    check_retimed("shared_action", res.at("shared_action"), want, false);
    check_retimed("locked", res.at("locked"), want, false, {"rotation_euler[2]"});
    const std::string report = res["stdout"].get<std::string>();
    CHECK_TEXT(report.find("2 span(s) on 2 channel(s), 58 key(s) added, 0 replaced; 1 locked channel(s) left alone") !=
                   std::string::npos,
               report.c_str());
    check_retimed("bezier", res.at("bezier"), want, true);
    check_retimed("rerun", res.at("rerun"), want, true);
    // Retiming a retimed span replaces its in-betweens: the same keys as retiming it once.
    for (const auto& [channel, keys] : res["bezier"]["after"]["fcurves"].items()) {
        const json& again = res["rerun"]["after"]["fcurves"][channel];
        CHECK_EQUAL_TEXT(keys.size(), again.size(), ("rerun " + channel).c_str());
        for (std::size_t i = 0; i < keys.size() && i < again.size(); ++i)
            check_same_key(keys[i], again[i], "rerun " + channel + " key " + std::to_string(i));
    }
    // A failure says what went wrong (easecam's own message where easecam failed) and changes nothing.
    const std::map<std::string, std::string> said{
        {"unknown_take", "easecam curve:"},
        {"no_take", "give a take"},
        {"no_program", "was not found"},
    };
    for (const auto& [id, text] : said) {
        const json& got = res.at(id);
        CHECK_TEXT(got["result"].is_null(), id.c_str());
        const std::string error = got["error"].is_string() ? got["error"].get<std::string>() : "";
        CHECK_TEXT(error.find(text) != std::string::npos, (id + ": " + error).c_str());
        CHECK_TEXT(got["before"] == got["after"], (id + ": the shot changed").c_str());
    }
}

namespace {

// The simulated appliance serving its link until the test ends.
struct Appliance {
    pid_t pid = -1;
    Appliance(const Appliance&) = delete;
    Appliance& operator=(const Appliance&) = delete;
    Appliance(const std::vector<std::string>& argv, const std::string& log)
        : pid(easecam::test::spawn_process(argv, log)) {}
    ~Appliance() {
        if (pid <= 0) return;
        ::kill(pid, SIGTERM);
        int status = 0;
        ::waitpid(pid, &status, 0);
    }
};

}  // namespace

// "Newest from the appliance": the add-on asks easecam which take is the newest the designer
// kept (take 3 is rejected by a long press, so take 2), pulls it into the library and retimes
// with it; the result is easecam apply's for that take.
TEST(BlenderAddon, PullsTheNewestKeptTakeFromTheApplianceAndRetimesWithIt) {
    std::string blender;
    if (blender_missing(blender)) TEST_EXIT;
#ifndef EASECAM_DAEMON
    UT_PRINT("SKIPPED: this build has no easecamd (the simulated appliance)");
    std::printf("\nSKIPPED: this build has no easecamd (the simulated appliance)\n");
    TEST_EXIT;
#else
    ScratchDir dir("easecam-blender-pull");
    easecam::synth::GestureSpec spec;
    spec.dx = 60;
    spec.rest_before = 20;
    spec.move_frames = 30;
    spec.rest_after = 40;
    CHECK(easecam::synth::write_gesture_y4m(dir / "gesture.y4m", easecam::synth::render_gesture(spec)).ok());
    // Take 1: frames 2..13 (no move); take 2: frames 17..60, the whole move (20..50); take 3:
    // 64..76, then a 2 s hold while idle marks take 3 rejected. (A take needs 10 frames.)
    easecam::test::spit(dir / "takes.btn", "f0 press\nf1 release\nf13 press\nf14 release\n"
                                           "f15 press\nf16 release\nf60 press\nf61 release\n"
                                           "f62 press\nf63 release\nf76 press\nf77 release\n"
                                           "f79 press\nf140 release\n");
    const std::string link = dir / "link", log = dir / "easecamd.log";
    Appliance appliance({EASECAM_DAEMON, "--sim", "--frames", dir / "gesture.y4m", "--button", dir / "takes.btn",
                         "--link", link, "--store", dir / "device", "--stay"},
                        log);
    std::string said;
    for (int i = 0; i < 300 * EASECAM_TEST_TIME_SCALE; ++i) {
        said = easecam::test::slurp(log);
        if (said.find("marked rejected") != std::string::npos && fs::exists(link)) break;
        ::usleep(100000);
    }
    CHECK_TEXT(said.find("take 3: marked rejected") != std::string::npos, said.c_str());
    const std::string library = dir / "library";
    const json res = run_blender(blender, dir, json::array({{{"id", "pulled"}, {"source", "PULL"}, {"mode", "BAKED"}}}),
                                 {"EASECAM_PORT=" + link, "EASECAM_LIBRARY=" + library});
    const json& got = res.at("pulled");
    CHECK_TEXT(got["error"].is_null(), got["error"].dump().c_str());
    const std::string take = library + "/takes/take-000002";
    const std::string report = res["stdout"].get<std::string>();
    CHECK_TEXT(report.find("easecam timing of take-000002 (baked)") != std::string::npos, report.c_str());
    CHECK(fs::exists(take + "/analysis.json"));
    CHECK_FALSE(fs::exists(library + "/takes/take-000003"));
    std::map<std::string, Expected> want;
    for (const Span& s : kSpans) want[s.channel] = easecam_apply(take, s);
    check_retimed("pulled", got, want, false);
#endif
}
