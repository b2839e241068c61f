// Our exports read by programs nobody on the project wrote (docs/exports.md "Verification"):
//   - Khronos glTF-Validator (npm gltf-validator): 0 errors and 0 warnings on every glTF/GLB;
//   - Blender (Debian): imports the glTF and the .chan (bundled add-on) and runs the bpy script;
//     what it plays at every frame equals our curve within 1e-4 of the move; its easing modes
//     equal our named eases;
//   - assimp (assimp-utils): reads the LightWave .mot (and the glTF) keys back.
// A test whose reader is absent prints "SKIPPED: ..." and stops (scripts/install-deps.sh
// --with-interop installs them all; .ci/run does).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "curve_ease.h"
#include "curve_options.h"
#include "export_fixture.h"
#include "take_input.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::host;
namespace fs = std::filesystem;

namespace {

const bool kTablesBuilt = !export_formats().empty() && !named_eases().empty();

const std::string kDir = EASECAM_BUILD_DIR "/interop";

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

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// Runs a shell command with output into `log`; returns its exit status.
int run_command(const std::string& command, const std::string& log) {
    const int rc = std::system((command + " >" + log + " 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

// Where scripts/install-deps.sh --with-interop puts the npm readers (gltf-validator, three).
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

// The realistic request: the test take's curve at a 24 fps scene (48 frames), from frame 5,
// y 0 -> 7 and z 1 -> -2.
ExportRequest take_request(bool fitted, std::optional<HandleLength> eased = std::nullopt) {
    auto take = load_take(EASECAM_SOURCE_DIR "/tests/host/fixtures/take-0007");
    CHECK(take.ok());
    CurveChoices c;
    c.fps = 24;
    auto d = derive_curve(*take, c);
    CHECK(d.ok());
    ExportRequest r;
    r.curve = apply_timing(d->p, KeyValues{{0, 1}, {7, -2}}, d->fps, 5).value();
    r.axes = {1, 2};
    r.node = "Mover";
    r.take_name = "take-0007";
    if (fitted) r.fit = fit_keys(r.curve.cumulative, 1e-3);
    if (eased) r.eased = fit_eased_keys(r.curve.cumulative, 1e-3, *eased);
    return r;
}

std::string write_export(const std::string& name, const std::string& format, const ExportRequest& r) {
    fs::create_directories(kDir);
    auto text = render_export(format, r);
    CHECK_TEXT(text.ok(), text.ok() ? "" : text.error().message.c_str());
    const std::string path = kDir + "/" + name;
    std::ofstream(path, std::ios::binary) << *text;
    return path;
}

// Our value of channel c at scene frame f: the baked samples (held outside the move), or the
// fitted curve.
double ours(const ExportRequest& r, int channel, double frame) {
    const auto c = static_cast<std::size_t>(channel);
    const double xs = r.curve.keys.from[c], xe = r.curve.keys.to[c];
    const double k = frame - r.curve.start_frame;
    double P;
    if (r.eased) {
        P = evaluate_eased(*r.eased, k);
    } else if (r.fit) {
        P = evaluate_fit(*r.fit, k);
    } else {
        const int i = std::clamp(static_cast<int>(std::lround(k)), 0, r.curve.frames());
        P = r.curve.cumulative[static_cast<std::size_t>(i)];
    }
    return xs + (xe - xs) * P;
}

double tolerance(const ExportRequest& r) {
    double range = 0;
    for (int c = 0; c < r.curve.channels(); ++c)
        range = std::max(range, std::abs(r.curve.keys.to[static_cast<std::size_t>(c)] -
                                         r.curve.keys.from[static_cast<std::size_t>(c)]));
    return 1e-4 * range;
}

}  // namespace

TEST_GROUP(Readers){};

TEST(Readers, KhronosGltfValidatorReportsNoErrorsOrWarnings) {
    const auto node = find_program("node");
    const std::string prefix = npm_prefix();
    if (!node || !fs::exists(prefix + "/node_modules/gltf-validator/package.json")) {
        skip("glTF-Validator not found (need node and " + prefix +
             "/node_modules/gltf-validator; run scripts/install-deps.sh --with-interop)");
        TEST_EXIT;
    }
    std::vector<std::string> files{
        write_export("take.gltf", "gltf", take_request(false)),
        write_export("take.glb", "glb", take_request(false)),
        write_export("take.fit.gltf", "gltf", take_request(true)),
        write_export("take.fit.glb", "glb", take_request(true)),
        write_export("fixture.gltf", "gltf", easecam::host::testing::fixture_request(false)),
        write_export("take.eased.gltf", "gltf", take_request(false, HandleLength::third_of_span)),
        write_export("take.eased.glb", "glb", take_request(false, HandleLength::third_of_span)),
        write_export("overshoot.eased.gltf", "gltf", easecam::host::testing::overshoot_request(HandleLength::third_of_span)),
        write_export("overshoot.gltf", "gltf", easecam::host::testing::overshoot_request(std::nullopt)),
    };
    std::string cmd = *node + " " EASECAM_SOURCE_DIR "/tests/interop/validate_gltf.js " + prefix;
    for (const auto& f : files) cmd += " " + f;
    const std::string log = kDir + "/gltf-validator.log";
    const int rc = run_command(cmd, log);
    const std::string out = read_file(log);
    UT_PRINT(out.c_str());
    CHECK_EQUAL_TEXT(0, rc, out.c_str());
    int reports = 0;
    std::stringstream lines(out);
    for (std::string line; std::getline(lines, line);) {
        if (line.empty() || line[0] != '{') continue;
        const auto j = nlohmann::json::parse(line);
        CHECK_EQUAL_TEXT(0, j["errors"].get<int>(), line.c_str());
        CHECK_EQUAL_TEXT(0, j["warnings"].get<int>(), line.c_str());
        ++reports;
    }
    CHECK_EQUAL(static_cast<int>(files.size()), reports);
}

// three.js (npm three, GLTFLoader + AnimationMixer) plays every glTF/GLB at every frame as we
// do, CUBICSPLINE included: the reader of eased glTF keys, whose tangents Blender 3.4 drops.
TEST(Readers, ThreeJsPlaysEveryGltfWithOurValues) {
    const auto node = find_program("node");
    const std::string prefix = npm_prefix();
    if (!node || !fs::exists(prefix + "/node_modules/three/package.json")) {
        skip("three.js not found (need node and " + prefix +
             "/node_modules/three; run scripts/install-deps.sh --with-interop)");
        TEST_EXIT;
    }
    using nlohmann::json;
    struct Case {
        std::string file;
        ExportRequest r;
        std::string interpolation;
    };
    const ExportRequest baked = take_request(false), eased = take_request(false, HandleLength::third_of_span);
    const ExportRequest overshoot = easecam::host::testing::overshoot_request(HandleLength::third_of_span, 3);
    const std::vector<Case> cases{
        {write_export("three.gltf", "gltf", baked), baked, "LINEAR"},
        {write_export("three.glb", "glb", baked), baked, "LINEAR"},
        {write_export("three.fit.gltf", "gltf", take_request(true)), take_request(true), "CUBICSPLINE"},
        {write_export("three.eased.gltf", "gltf", eased), eased, "CUBICSPLINE"},
        {write_export("three.eased.glb", "glb", eased), eased, "CUBICSPLINE"},
        {write_export("three.overshoot.eased.gltf", "gltf", overshoot), overshoot, "CUBICSPLINE"},
    };
    for (const Case& c : cases) {
        const ExportRequest& r = c.r;
        const int first = r.curve.start_frame - 2, last = r.curve.start_frame + r.curve.frames() + 2;
        const std::string log = c.file + ".three.log";
        const int rc = run_command(*node + " " EASECAM_SOURCE_DIR "/tests/interop/three_gltf.mjs " + prefix + " " + c.file +
                                       " Mover " + fmt::format("{} {} {}", r.curve.fps, first, last),
                                   log);
        const std::string out = read_file(log);
        CHECK_EQUAL_TEXT(0, rc, out.c_str());
        if (rc != 0) continue;
        const json got = json::parse(out);
        CHECK_TEXT(got["interpolation"] == json::array({c.interpolation}), (c.file + ": " + got["interpolation"].dump()).c_str());
        const double range = tolerance(r) / 1e-4;
        for (int f = first; f <= last; ++f) {
            const auto t = got["translation"][static_cast<std::size_t>(f - first)].get<std::vector<double>>();
            const std::string where = c.file + " frame " + std::to_string(f);
            // float32 keys: our curve within 1e-4 of the move; `easecam apply`'s baked values
            // within the fit's tolerance.
            const int k = std::clamp(f - r.curve.start_frame, 0, r.curve.frames());
            for (int ch = 0; ch < r.curve.channels(); ++ch) {
                const double v = t[static_cast<std::size_t>(r.axes[static_cast<std::size_t>(ch)])];
                DOUBLES_EQUAL_TEXT(ours(r, ch, f), v, tolerance(r), where.c_str());
                const double fit_tolerance = r.eased ? r.eased->tolerance : r.fit ? r.fit->tolerance : 0;
                DOUBLES_EQUAL_TEXT(r.curve.values[static_cast<std::size_t>(k)][static_cast<std::size_t>(ch)], v,
                                   (fit_tolerance + 1e-4) * range, where.c_str());
            }
            if (r.axes[0] != 0) DOUBLES_EQUAL_TEXT(0.0, t[0], 1e-9, where.c_str());
        }
    }
    // Rotation: our degrees about z as a quaternion at every frame; scale: the values.
    ExportRequest rotation = baked, scale = baked;
    rotation.target.property = ChannelTarget::Property::rotation;
    rotation.curve = apply_timing(from_cumulative(baked.curve.cumulative), KeyValues{{0}, {90}}, 24, 5).value();
    rotation.axes = {2};
    scale.target.property = ChannelTarget::Property::scale;
    scale.curve = apply_timing(from_cumulative(baked.curve.cumulative), KeyValues{{1}, {2.5}}, 24, 5).value();
    scale.axes = {1};
    for (const ExportRequest* r : {&rotation, &scale}) {
        const bool turn = r == &rotation;
        const std::string file = write_export(turn ? "three.rotation.gltf" : "three.scale.gltf", "gltf", *r);
        const int last = r->curve.start_frame + r->curve.frames();
        const int rc = run_command(*node + " " EASECAM_SOURCE_DIR "/tests/interop/three_gltf.mjs " + prefix + " " + file +
                                       " Mover 24 " + std::to_string(r->curve.start_frame) + " " + std::to_string(last),
                                   file + ".three.log");
        CHECK_EQUAL_TEXT(0, rc, read_file(file + ".three.log").c_str());
        if (rc != 0) continue;
        const json got = json::parse(read_file(file + ".three.log"));
        for (int k = 0; k <= r->curve.frames(); ++k) {
            const double v = r->curve.values[static_cast<std::size_t>(k)][0];
            const std::string where = file + " frame " + std::to_string(k);
            if (turn) {
                const auto q = got["rotation"][static_cast<std::size_t>(k)].get<std::vector<double>>();
                const double half = v * 3.14159265358979323846 / 360;
                DOUBLES_EQUAL_TEXT(std::sin(half), q[2], 1e-6, where.c_str());
                DOUBLES_EQUAL_TEXT(std::cos(half), q[3], 1e-6, where.c_str());
            } else {
                const auto s = got["scale"][static_cast<std::size_t>(k)].get<std::vector<double>>();
                DOUBLES_EQUAL_TEXT(v, s[1], 1e-6, where.c_str());
                DOUBLES_EQUAL_TEXT(1.0, s[0], 0, where.c_str());
            }
        }
    }
}

namespace {

struct AssimpKey {
    double time;
    std::array<double, 3> v;
};

// PositionKey entries of the first NodeAnim of an `assimp dump` XML file, and its tick rate.
std::vector<AssimpKey> assimp_position_keys(const std::string& xml, double& ticks_per_second) {
    std::vector<AssimpKey> keys;
    const auto tick = xml.find("tick_cnt=\"");
    ticks_per_second = tick == std::string::npos ? 0 : std::stod(xml.substr(tick + 10));
    for (std::size_t at = xml.find("<PositionKey time=\""); at != std::string::npos;
         at = xml.find("<PositionKey time=\"", at + 1)) {
        AssimpKey k{};
        k.time = std::stod(xml.substr(at + 19));
        std::stringstream vals(xml.substr(xml.find('>', at) + 1));
        vals >> k.v[0] >> k.v[1] >> k.v[2];
        keys.push_back(k);
    }
    return keys;
}

}  // namespace

TEST(Readers, AssimpReadsTheLightWaveMotionAndGltfKeysBack) {
    const auto assimp = find_program("assimp");
    if (!assimp) {
        skip("assimp not found (Debian package assimp-utils; scripts/install-deps.sh --with-interop)");
        TEST_EXIT;
    }
    const ExportRequest r = take_request(false);
    struct Case {
        std::string file;
        double z_sign;  // assimp turns LightWave's left-handed axes right-handed: z -> -z
    };
    const std::array<Case, 2> cases{{{write_export("take.mot", "mot", r), -1}, {write_export("take.gltf", "gltf", r), 1}}};
    for (const Case& c : cases) {
        const std::string xml = c.file + ".assxml";
        // -r: no validation; assimp's fixed 0..60 frame window at 25 fps rejects longer motions.
        const int rc = run_command(*assimp + " dump " + c.file + " " + xml + " -r", c.file + ".assimp.log");
        CHECK_EQUAL_TEXT(0, rc, read_file(c.file + ".assimp.log").c_str());
        double tps = 0;
        const auto keys = assimp_position_keys(read_file(xml), tps);
        CHECK_EQUAL_TEXT(r.curve.samples(), static_cast<int>(keys.size()), c.file.c_str());
        CHECK(tps > 0);
        for (int k = 0; k < static_cast<int>(keys.size()) && k < r.curve.samples(); ++k) {
            const AssimpKey& key = keys[static_cast<std::size_t>(k)];
            DOUBLES_EQUAL(r.curve.seconds(k), key.time / tps, 1e-5);
            DOUBLES_EQUAL(0.0, key.v[0], 1e-6);
            DOUBLES_EQUAL(ours(r, 0, r.curve.frame(k)), key.v[1], 1e-5);
            DOUBLES_EQUAL(ours(r, 1, r.curve.frame(k)), c.z_sign * key.v[2], 1e-5);
        }
    }
}

TEST(Readers, BlenderPlaysEveryExportWithOurValues) {
    const auto blender = find_program("blender");
    if (!blender) {
        skip("blender not found (Debian package blender; scripts/install-deps.sh --with-interop)");
        TEST_EXIT;
    }
    const ExportRequest baked = take_request(false);
    const ExportRequest fitted = take_request(true);
    const ExportRequest eased = take_request(false, HandleLength::free);
    const ExportRequest eased_gltf = take_request(false, HandleLength::third_of_span);
    std::vector<int> frames;
    for (int f = baked.curve.start_frame - 2; f <= baked.curve.start_frame + baked.curve.frames() + 2; ++f)
        frames.push_back(f);
    using nlohmann::json;
    json jobs = json::array();
    auto job = [&](const std::string& id, const std::string& kind, const std::string& file) {
        jobs.push_back({{"id", id}, {"kind", kind}, {"file", file}, {"fps", baked.curve.fps}, {"node", "Mover"},
                        {"frames", frames}});
    };
    job("gltf", "gltf", write_export("blender.gltf", "gltf", baked));
    job("glb", "gltf", write_export("blender.glb", "glb", baked));
    job("gltf_fit", "gltf", write_export("blender.fit.gltf", "gltf", fitted));
    job("chan", "chan", write_export("blender.chan", "chan", baked));
    job("bpy", "bpy", write_export("blender.py", "bpy", baked));
    job("bpy_fit", "bpy", write_export("blender.fit.py", "bpy", fitted));
    job("bpy_eased", "bpy", write_export("blender.eased.py", "bpy", eased));
    job("gltf_eased", "gltf", write_export("blender.eased.gltf", "gltf", eased_gltf));
    // The overshooting move (x 0 -> 2, below 0 and above 2 between) at its own frames and rate.
    const ExportRequest overshoot = easecam::host::testing::overshoot_request(std::nullopt, 3);
    const ExportRequest overshoot_eased = easecam::host::testing::overshoot_request(HandleLength::free, 3);
    std::vector<int> overshoot_frames;
    for (int f = 1; f <= 3 + overshoot.curve.frames() + 2; ++f) overshoot_frames.push_back(f);
    auto overshoot_job = [&](const std::string& id, const std::string& kind, const std::string& file) {
        jobs.push_back({{"id", id}, {"kind", kind}, {"file", file}, {"fps", overshoot.curve.fps}, {"node", "Mover"},
                        {"frames", overshoot_frames}});
    };
    overshoot_job("overshoot_bpy", "bpy", write_export("overshoot.py", "bpy", overshoot));
    overshoot_job("overshoot_bpy_eased", "bpy", write_export("overshoot.eased.py", "bpy", overshoot_eased));
    overshoot_job("overshoot_gltf", "gltf", write_export("overshoot.gltf", "gltf", overshoot));
    const auto& eases = named_eases();
    constexpr int kEaseFrames = 20;
    for (std::size_t i = 0; i < eases.size(); ++i) {
        const std::string& bl = eases[i].blender;
        if (bl.empty()) continue;
        const auto slash = bl.find('/');
        jobs.push_back({{"id", eases[i].name}, {"kind", "ease"}, {"interpolation", bl.substr(0, slash)},
                        {"easing", slash == std::string::npos ? "" : bl.substr(slash + 1)},
                        {"frames", kEaseFrames}});
        if (bl.rfind("BACK", 0) == 0) jobs.back()["back"] = 1.70158;
    }
    const std::string manifest = kDir + "/blender-manifest.json", results = kDir + "/blender-results.json";
    std::ofstream(manifest) << json{{"jobs", jobs}}.dump(1);
    fs::remove(results);
    const std::string log = kDir + "/blender.log";
    const int rc = run_command(*blender + " -b --factory-startup --python-exit-code 1 --python " EASECAM_SOURCE_DIR
                                  "/tests/interop/blender_check.py -- " + manifest + " " + results,
                       log);
    CHECK_EQUAL_TEXT(0, rc, read_file(log).c_str());
    const json res = json::parse(read_file(results));
    UT_PRINT(("Blender " + res["blender"].get<std::string>()).c_str());

    // Blender axes: glTF and the .chan add-on (z_up) map (x, y, z) to (x, -z, y); bpy is as given.
    auto check_locations = [&](const std::string& id, const ExportRequest& r, bool y_up, bool keys_only) {
        const json& got = res.at(id);
        DOUBLES_EQUAL(r.curve.fps, got["fps"].get<double>(), 1e-9);
        const double tol = tolerance(r);
        std::vector<double> key_frames;
        if (keys_only)
            for (const FitKey& k : r.fit->keys) key_frames.push_back(r.curve.start_frame + k.frame);
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const double f = frames[i];
            if (keys_only && std::find(key_frames.begin(), key_frames.end(), f) == key_frames.end()) continue;
            const auto loc = got["location"][i].get<std::vector<double>>();
            const double y = y_up ? loc[2] : loc[1];
            const double z = y_up ? -loc[1] : loc[2];
            const std::string where = id + " frame " + std::to_string(frames[i]);
            DOUBLES_EQUAL_TEXT(0.0, loc[0], tol, where.c_str());
            DOUBLES_EQUAL_TEXT(ours(r, 0, f), y, tol, where.c_str());
            DOUBLES_EQUAL_TEXT(ours(r, 1, f), z, tol, where.c_str());
        }
    };
    check_locations("gltf", baked, true, false);
    check_locations("glb", baked, true, false);
    check_locations("bpy", baked, false, false);
    check_locations("bpy_fit", fitted, false, false);
    // Eased keys: Blender plays the bpy script's handles as our curve at every frame; its glTF
    // importer keeps the CUBICSPLINE key values and drops their tangents (below), so only keys.
    check_locations("bpy_eased", eased, false, false);
    {
        ExportRequest keys_of = eased_gltf;
        keys_of.fit = CurveFit{};
        for (const EasedKey& k : eased_gltf.eased->keys) keys_of.fit->keys.push_back({k.frame, k.value, 0});
        const json& got = res.at("gltf_eased");
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const double f = frames[i];
            bool key = false;
            for (const FitKey& k : keys_of.fit->keys) key = key || f == eased_gltf.curve.start_frame + k.frame;
            if (!key) continue;
            const auto loc = got["location"][i].get<std::vector<double>>();
            DOUBLES_EQUAL_TEXT(ours(eased_gltf, 0, f), loc[2], tolerance(eased_gltf), ("gltf_eased frame " + std::to_string(f)).c_str());
        }
    }
    // The overshoot: x below 0 and above 2 where the curve dips and overshoots, in every reader.
    for (const auto& [id, r, y_up] : std::vector<std::tuple<std::string, const ExportRequest*, bool>>{
             {"overshoot_bpy", &overshoot, false}, {"overshoot_bpy_eased", &overshoot_eased, false},
             {"overshoot_gltf", &overshoot, true}}) {
        const json& got = res.at(id);
        double lo = 0, hi = 0;
        for (std::size_t i = 0; i < overshoot_frames.size(); ++i) {
            const double x = got["location"][i].get<std::vector<double>>()[0];
            DOUBLES_EQUAL_TEXT(ours(*r, 0, overshoot_frames[i]), x, 2 * 1e-4 * (y_up ? 10 : 1),
                               (id + " frame " + std::to_string(overshoot_frames[i])).c_str());
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
        CHECK_TEXT(lo < -0.1 && hi > 2.1, id.c_str());
    }
    // Blender 3.4's glTF importer keeps CUBICSPLINE key values but drops their tangents
    // (io_scene_gltf2 .../gltf2_blender_animation_node.py, "TODO manage tangent?"), so only the
    // key values can match there.
    check_locations("gltf_fit", fitted, true, true);
    // The .chan add-on keys every line at its integer frame: compare on the file's frames.
    {
        const json& got = res.at("chan");
        const double tol = tolerance(baked);
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const int k = frames[i] - baked.curve.start_frame;
            if (k < 0 || k > baked.curve.frames()) continue;
            const auto loc = got["location"][i].get<std::vector<double>>();
            DOUBLES_EQUAL_TEXT(ours(baked, 0, frames[i]), loc[2], tol, ("chan frame " + std::to_string(frames[i])).c_str());
            DOUBLES_EQUAL_TEXT(ours(baked, 1, frames[i]), -loc[1], tol, ("chan frame " + std::to_string(frames[i])).c_str());
        }
    }
    // Blender's easing modes are the named eases we say they are.
    int ease_checks = 0;
    for (std::size_t i = 0; i < eases.size(); ++i) {
        if (eases[i].blender.empty()) continue;
        const auto values = res.at(eases[i].name)["values"].get<std::vector<double>>();
        for (int f = 0; f <= kEaseFrames; ++f)
            DOUBLES_EQUAL_TEXT(evaluate_named(i, static_cast<double>(f) / kEaseFrames), values[static_cast<std::size_t>(f)],
                               2e-3, (eases[i].name + " frame " + std::to_string(f)).c_str());
        ++ease_checks;
    }
    CHECK(ease_checks >= 28);
}

namespace {

// One key of a Blender F-curve as blender_shot.py reports it: frame, value, interpolation,
// easing, left handle type, x, y, right handle type, x, y.
using BlenderKey = nlohmann::json;

std::string describe(const BlenderKey& k) { return k.dump(); }

// Same key: position, interpolation, easing and handle types; with `handles`, handle positions.
void check_same_key(const BlenderKey& want, const BlenderKey& got, bool handles, const std::string& where) {
    const std::string what = where + ": want " + describe(want) + ", got " + describe(got);
    for (int i : {0, 1}) DOUBLES_EQUAL_TEXT(want[i].get<double>(), got[i].get<double>(), 1e-6, what.c_str());
    for (int i : {2, 3, 4, 7}) CHECK_EQUAL_TEXT(want[i].get<std::string>(), got[i].get<std::string>(), what.c_str());
    if (handles)
        for (int i : {5, 6, 8, 9}) DOUBLES_EQUAL_TEXT(want[i].get<double>(), got[i].get<double>(), 1e-5, what.c_str());
}

}  // namespace

// A bpy script run inside an operator's shot (24 fps, frames 1001-1100, the move
// X 5 -> 9 keyed at 1010 and 1040) changes nothing but the channel it keys: the scene's rate and
// range stay, the other channel stays, and on the keyed channel only the keys inside the written
// frames are replaced.
TEST(Readers, BlenderScriptChangesNothingButTheChannelItKeys) {
    const auto blender = find_program("blender");
    if (!blender) {
        skip("blender not found (Debian package blender; scripts/install-deps.sh --with-interop)");
        TEST_EXIT;
    }
    auto take = load_take(EASECAM_SOURCE_DIR "/tests/host/fixtures/take-0007");
    CHECK(take.ok());
    auto request = [&](std::optional<double> fps, std::optional<int> frames, double from, double to, int start,
                       bool fitted) {
        CurveChoices c;
        c.fps = fps;
        c.frames = frames;
        auto d = derive_curve(*take, c);
        CHECK(d.ok());
        ExportRequest r;
        r.curve = apply_timing(d->p, KeyValues{{from}, {to}}, d->fps, start).value();
        r.axes = {0};
        r.node = "Mover";
        r.take_name = "take-0007";
        if (fitted) r.fit = fit_keys(r.curve.cumulative, 1e-3);
        return r;
    };
    struct Job {
        std::string id;
        ExportRequest r;
        bool new_neighbours;  // the written span lies away from the shot's keys
    };
    std::vector<Job> jobs{
        // `easecam export TAKE --format bpy --from 0 --to 2`: the take's rate, frames from 0.
        {"default", request(std::nullopt, std::nullopt, 0, 2, 0, false), true},
        // `--from 5 --to 9 --start 1010 --frames 30 --fps 24`, baked and fitted.
        {"matching", request(24.0, 30, 5, 9, 1010, false), false},
        {"matching_fit", request(24.0, 30, 5, 9, 1010, true), false},
    };
    std::vector<int> frames;
    for (int f = -2; f <= 60; ++f) frames.push_back(f);
    for (int f = 995; f <= 1105; ++f) frames.push_back(f);
    using nlohmann::json;
    json scripts = json::array();
    for (const Job& j : jobs) scripts.push_back({{"id", j.id}, {"file", write_export("shot." + j.id + ".py", "bpy", j.r)}});
    const std::string manifest = kDir + "/blender-shot-manifest.json", results = kDir + "/blender-shot-results.json";
    std::ofstream(manifest) << json{{"scripts", scripts}, {"frames", frames}}.dump(1);
    fs::remove(results);
    const std::string log = kDir + "/blender-shot.log";
    const int rc = run_command(*blender + " -b --factory-startup --python-exit-code 1 --python " EASECAM_SOURCE_DIR
                                          "/tests/interop/blender_shot.py -- " + manifest + " " + results,
                               log);
    CHECK_EQUAL_TEXT(0, rc, read_file(log).c_str());
    const json res = json::parse(read_file(results));
    // The default script, made for the take's 30 fps, says so instead of changing the scene; the
    // matching ones (24 fps) say nothing.
    const std::string said = read_file(log);
    const std::string warning = "easecam: warning: the scene plays 24 fps but these keys were made for 30 fps";
    const auto at = said.find(warning);
    CHECK_TEXT(at != std::string::npos, said.c_str());
    CHECK_TEXT(at == std::string::npos || said.find("easecam: warning", at + 1) == std::string::npos, said.c_str());

    for (const Job& j : jobs) {
        const json& before = res.at(j.id).at("before");
        const json& after = res.at(j.id).at("after");
        const double first = j.r.curve.frame(0), last = j.r.curve.frame(j.r.curve.frames());
        // The scene: rate, range, objects and the active one as they were.
        for (const char* key : {"fps", "fps_base", "frame_start", "frame_end", "objects", "active"})
            CHECK_TEXT(before[key] == after[key], (j.id + ": scene " + key + " was " + before[key].dump() + ", is " +
                                                   after[key].dump()).c_str());
        CHECK_EQUAL(24, after["fps"].get<int>());
        CHECK_EQUAL(1001, after["frame_start"].get<int>());
        CHECK_EQUAL(1100, after["frame_end"].get<int>());
        // The other channel: every key and every frame as it was.
        const json& y0 = before["fcurves"]["location[1]"];
        const json& y1 = after["fcurves"]["location[1]"];
        CHECK_EQUAL_TEXT(y0.size(), y1.size(), (j.id + ": location[1] keys").c_str());
        for (std::size_t i = 0; i < y0.size() && i < y1.size(); ++i)
            check_same_key(y0[i], y1[i], true, j.id + " location[1] key " + std::to_string(i));
        for (std::size_t i = 0; i < frames.size(); ++i)
            DOUBLES_EQUAL_TEXT(before["y"][i].get<double>(), after["y"][i].get<double>(), 1e-9,
                               (j.id + ": y at frame " + std::to_string(frames[i])).c_str());
        // The keyed channel: the keys outside the written frames stay; inside them are ours.
        auto outside = [&](const json& keys) {
            std::vector<json> out;
            for (const json& k : keys)
                if (k[0].get<double>() < first - 1e-4 || k[0].get<double>() > last + 1e-4) out.push_back(k);
            return out;
        };
        const auto x0 = outside(before["fcurves"]["location[0]"]);
        const auto x1 = outside(after["fcurves"]["location[0]"]);
        CHECK_EQUAL_TEXT(x0.size(), x1.size(), (j.id + ": location[0] keys outside the written frames").c_str());
        for (std::size_t i = 0; i < x0.size() && i < x1.size(); ++i)
            check_same_key(x0[i], x1[i], true, j.id + " location[0] outside key " + std::to_string(i));
        const std::size_t inside = after["fcurves"]["location[0]"].size() - x1.size();
        CHECK_EQUAL_TEXT(j.r.fit ? j.r.fit->keys.size() : static_cast<std::size_t>(j.r.curve.samples()), inside,
                         (j.id + ": keys written").c_str());
        // Every frame: ours inside the written frames, as before outside them; with the span away
        // from the shot's keys, from the shot's first key (1001) on (before it the channel now
        // comes from the new keys).
        const double settle = j.new_neighbours ? 1001 : -1e9;
        for (std::size_t i = 0; i < frames.size(); ++i) {
            const double f = frames[i];
            const std::string where = j.id + ": x at frame " + std::to_string(frames[i]);
            const double got = after["x"][i].get<double>();
            if (f >= first && f <= last)
                DOUBLES_EQUAL_TEXT(ours(j.r, 0, f), got, tolerance(j.r), where.c_str());
            else if (f >= settle && (f < first || f > last))
                DOUBLES_EQUAL_TEXT(before["x"][i].get<double>(), got, 1e-5, where.c_str());
        }
    }
}

// ---- After Effects script (ae-jsx) under node, against a mock of the scripting API --------

namespace {

// Runs tests/interop/ae_mock.js on `script` in `scene`; its JSON report (comp, alerts, keys).
nlohmann::json run_ae_mock(const std::string& node, const std::string& script, const nlohmann::json& scene,
                           const std::string& id) {
    const std::string scene_path = kDir + "/ae-mock." + id + ".json", log = kDir + "/ae-mock." + id + ".log";
    std::ofstream(scene_path) << scene.dump(1);
    const int rc = run_command(node + " " EASECAM_SOURCE_DIR "/tests/interop/ae_mock.js " + script + " " + scene_path, log);
    const std::string out = read_file(log);
    CHECK_EQUAL_TEXT(0, rc, out.c_str());
    return rc == 0 ? nlohmann::json::parse(out) : nlohmann::json::object();
}

// The keys the mock recorded, at comp frames, with the value `value_of(key)` and the ease of
// dimension `dim` (0 for Position's single, spatial one).
template <typename ValueOf>
std::vector<easecam::host::testing::AeKey> recorded_keys(const nlohmann::json& keys, double rate, std::size_t dim,
                                                        ValueOf value_of) {
    std::vector<easecam::host::testing::AeKey> out;
    for (const auto& k : keys) {
        const auto& in = k["easeIn"][dim];
        const auto& o = k["easeOut"][dim];
        out.push_back({k["time"].get<double>() * rate, value_of(k), {in["speed"].get<double>(), in["influence"].get<double>()},
                       {o["speed"].get<double>(), o["influence"].get<double>()}});
    }
    return out;
}

nlohmann::json transform_scene(double rate, bool three_d, bool separated) {
    using nlohmann::json;
    json position = three_d ? json::array({500, 0, 0}) : json::array({960, 540});
    json props = {{"ADBE Position", {{"value", position}, {"spatial", true}, {"separated", separated}}},
                  {"ADBE Position_0", {{"value", 960}}}, {"ADBE Position_1", {{"value", 540}}},
                  {"ADBE Position_2", {{"value", 0}}},   {"ADBE Rotate X", {{"value", 0}}},
                  {"ADBE Rotate Y", {{"value", 0}}},     {"ADBE Rotate Z", {{"value", 0}}},
                  {"ADBE Scale", {{"value", json::array({100, 100, 100})}, {"keys", json::array({json::array({1.5, json::array({50, 60, 70})})})}}}};
    return {{"comp", {{"frameRate", rate}, {"duration", 12}, {"workAreaStart", 0.5}, {"workAreaDuration", 4},
                      {"layers", json::array({{{"name", "Ball"}, {"selected", true}, {"threeD", three_d}, {"properties", props}}})}}}};
}

}  // namespace

// The mock is not After Effects: this proves the script is valid JavaScript, calls the API as
// the Scripting Guide describes it, and sets the keys and eases that play our curve (rebuilt
// from the recorded speed and influence) while leaving the comp and the other keys alone.
TEST(Readers, AfterEffectsScriptKeysTheSelectedLayerThroughTheScriptingApi) {
    const auto node = find_program("node");
    if (!node) {
        skip("node not found (Debian package nodejs; scripts/install-deps.sh --with-interop)");
        TEST_EXIT;
    }
    using nlohmann::json;
    using easecam::host::testing::ae_curve;
    // Eased y and z of a 3D layer's Position at 24 fps from frame 5: keys before, at the first
    // frame, inside and after the move; x is not keyed.
    const ExportRequest eased = take_request(false, HandleLength::free);
    const double rate = eased.curve.fps;
    json scene = transform_scene(rate, true, false);
    scene["comp"]["layers"][0]["properties"]["ADBE Position"]["keys"] =
        json::array({json::array({2 / rate, {500, 3, 3}}), json::array({5 / rate, {500, 4, 4}}),
                     json::array({20 / rate, {500, 9, 9}}), json::array({80 / rate, {500, 6, 6}})});
    const json before = scene;
    json got = run_ae_mock(*node, write_export("ae.eased.jsx", "ae-jsx", eased), scene, "eased");
    CHECK_TEXT(got["alerts"].empty(), got["alerts"].dump().c_str());
    CHECK_EQUAL(1u, got["undo"].size());
    for (const char* key : {"frameRate", "duration", "displayStartTime", "workAreaStart", "workAreaDuration"})
        CHECK_TEXT(got["comp"][key] == (before["comp"].contains(key) ? before["comp"][key] : json(0)), key);
    CHECK_EQUAL(1, got["properties"]["Ball/ADBE Scale"]["keys"].size());
    DOUBLES_EQUAL(60, got["properties"]["Ball/ADBE Scale"]["keys"][0]["value"][1].get<double>(), 0);
    const json& keys = got["properties"]["Ball/ADBE Position"]["keys"];
    CHECK_EQUAL(eased.eased->keys.size() + 2, keys.size());
    DOUBLES_EQUAL(2, keys.front()["time"].get<double>() * rate, 1e-9);  // the user's keys outside stay
    DOUBLES_EQUAL(80, keys.back()["time"].get<double>() * rate, 1e-9);
    DOUBLES_EQUAL(3, keys.front()["value"][1].get<double>(), 0);
    // The user's key at the first frame lent its in side (linear, AE's default ease).
    CHECK_EQUAL(6612, keys[1]["inType"].get<int>());
    CHECK_EQUAL(6613, keys[1]["outType"].get<int>());
    DOUBLES_EQUAL(16.666667, keys[1]["easeIn"][0]["influence"].get<double>(), 1e-9);
    // Position's speed is along its straight path: rebuild the distance travelled, then y and z.
    json ours_keys(keys.begin() + 1, keys.end() - 1);
    const auto first = ours_keys.front()["value"].get<std::vector<double>>();
    const auto last = ours_keys.back()["value"].get<std::vector<double>>();
    const double dy = last[1] - first[1], dz = last[2] - first[2], length = std::hypot(dy, dz);
    auto travelled = [&](const json& k) {
        return ((k["value"][1].get<double>() - first[1]) * dy + (k["value"][2].get<double>() - first[2]) * dz) / length;
    };
    const EasedFit played = ae_curve(recorded_keys(ours_keys, rate, 0, travelled), rate);
    for (int f = eased.curve.start_frame; f <= eased.curve.start_frame + eased.curve.frames(); ++f) {
        const double s = evaluate_eased(played, f) / length;
        const std::string where = "ae eased frame " + std::to_string(f);
        DOUBLES_EQUAL_TEXT(ours(eased, 0, f), first[1] + s * dy, tolerance(eased), where.c_str());
        DOUBLES_EQUAL_TEXT(ours(eased, 1, f), first[2] + s * dz, tolerance(eased), where.c_str());
        DOUBLES_EQUAL_TEXT(500, ours_keys[0]["value"][0].get<double>(), 0, where.c_str());
    }
    for (const json& k : ours_keys) CHECK(k["inTangent"] == json::array({0, 0, 0}) && k["autoBezier"] == false);

    // The overshooting move on a Position that is not separated: refused, nothing changed.
    const ExportRequest back = easecam::host::testing::overshoot_request(HandleLength::free, 3);
    const std::string back_file = write_export("ae.overshoot.jsx", "ae-jsx", back);
    got = run_ae_mock(*node, back_file, transform_scene(back.curve.fps, false, false), "overshoot");
    CHECK_EQUAL(1u, got["alerts"].size());
    STRCMP_CONTAINS("Separate Dimensions", got["alerts"].dump().c_str());
    CHECK(got["undo"].empty());
    CHECK(got["properties"]["Ball/ADBE Position"]["keys"].empty());
    // With Separate Dimensions on, X Position gets it, dip and overshoot included.
    got = run_ae_mock(*node, back_file, transform_scene(back.curve.fps, false, true), "overshoot-separated");
    CHECK_TEXT(got["alerts"].empty(), got["alerts"].dump().c_str());
    CHECK(got["properties"]["Ball/ADBE Position"]["keys"].empty());
    const EasedFit x = ae_curve(recorded_keys(got["properties"]["Ball/ADBE Position_0"]["keys"], back.curve.fps, 0,
                                              [](const json& k) { return k["value"].get<double>(); }),
                                back.curve.fps);
    double lo = 0, hi = 0;
    for (int f = 3; f <= 3 + back.curve.frames(); ++f) {
        DOUBLES_EQUAL_TEXT(ours(back, 0, f), evaluate_eased(x, f), 2e-4, ("ae overshoot frame " + std::to_string(f)).c_str());
        lo = std::min(lo, evaluate_eased(x, f));
        hi = std::max(hi, evaluate_eased(x, f));
    }
    CHECK(lo < -0.1 && hi > 2.1);

    // Baked Rotation (z) made for 24 fps in a 30 fps comp: one linear key a frame, on the frames
    // written, and a warning instead of a changed comp.
    ExportRequest rotation = take_request(false);
    rotation.target.property = ChannelTarget::Property::rotation;
    rotation.curve = apply_timing(from_cumulative(rotation.curve.cumulative), KeyValues{{0}, {90}}, 24, 5).value();
    rotation.axes = {2};
    got = run_ae_mock(*node, write_export("ae.rotation.jsx", "ae-jsx", rotation), transform_scene(30, false, false),
                      "rotation");
    CHECK_EQUAL(1u, got["alerts"].size());
    STRCMP_CONTAINS("the comp plays 30 fps but these keys were made for 24 fps", got["alerts"].dump().c_str());
    DOUBLES_EQUAL(30, got["comp"]["frameRate"].get<double>(), 0);
    const json& rz = got["properties"]["Ball/ADBE Rotate Z"]["keys"];
    CHECK_EQUAL(static_cast<std::size_t>(rotation.curve.samples()), rz.size());
    for (int k = 0; k < rotation.curve.samples() && k < static_cast<int>(rz.size()); ++k) {
        const json& key = rz[static_cast<std::size_t>(k)];
        DOUBLES_EQUAL(rotation.curve.frame(k), key["time"].get<double>() * 30, 1e-9);
        DOUBLES_EQUAL(rotation.curve.values[static_cast<std::size_t>(k)][0], key["value"].get<double>(), 1e-12);
        CHECK_EQUAL(6612, key["outType"].get<int>());
    }
}
