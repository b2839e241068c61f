// Every writer against a golden file (tests/interop/golden/) and against the rules of its format
// notes (../shared/reference/formats.md). Set EASECAM_UPDATE_GOLDEN=1 to rewrite the goldens
// after an intended change; then review the diff.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include "curve_ease.h"
#include "export_fixture.h"

#include <CppUTest/TestHarness.h>

using namespace easecam::host;
using easecam::host::testing::eased_request;
using easecam::host::testing::fixture_request;
using easecam::host::testing::overshoot_request;

namespace {

// The format table is built on first use; build it before CppUTest's leak checks start.
const bool kFormatsBuilt = !export_formats().empty() && !maya_linear_units().empty();

std::string golden_path(const std::string& name) { return EASECAM_SOURCE_DIR "/tests/interop/golden/" + name; }

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string render(const std::string& format, bool fitted) {
    auto text = render_export(format, fixture_request(fitted));
    CHECK_TEXT(text.ok(), text.ok() ? "" : text.error().message.c_str());
    return text.ok() ? *text : std::string();
}

void check_golden(const std::string& name, const std::string& text) {
    const std::string path = golden_path(name);
    if (std::getenv("EASECAM_UPDATE_GOLDEN")) {
        std::ofstream(path, std::ios::binary) << text;
        UT_PRINT(("updated golden " + path).c_str());
        return;
    }
    const std::string want = read_file(path);
    CHECK_TEXT(!want.empty(), ("golden file missing: " + path).c_str());
    if (want != text) {
        std::ofstream(EASECAM_BUILD_DIR "/" + name, std::ios::binary) << text;
        FAIL(("output differs from " + path + " (got " EASECAM_BUILD_DIR "/" + name + ")").c_str());
    }
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream s(text);
    for (std::string l; std::getline(s, l);) out.push_back(l);
    return out;
}

std::vector<std::string> tokens(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream s(line);
    for (std::string t; s >> t;) out.push_back(t);
    return out;
}

// The fixture's values: y = 7 P_k, z = 1 - 3 P_k at frames 0..6.
double want_y(int k) { return 7 * fixture_request(false).curve.cumulative[static_cast<std::size_t>(k)]; }
double want_z(int k) { return 1 - 3 * fixture_request(false).curve.cumulative[static_cast<std::size_t>(k)]; }

}  // namespace

TEST_GROUP(Golden){};

TEST(Golden, LightWaveMotionFollowsLwmo3) {
    const std::string text = render("mot", false);
    check_golden("curve.mot", text);
    const auto l = lines_of(text);
    CHECK_EQUAL(std::string("LWMO"), l[0]);
    CHECK_EQUAL(std::string("3"), l[1]);
    CHECK_EQUAL(std::string("NumChannels 9"), l[3]);
    int channels = 0, keys = 0;
    for (const std::string& line : l) {
        const auto t = tokens(line);
        if (!t.empty() && t[0] == "Channel") {
            CHECK_EQUAL(std::to_string(channels), t[1]);
            ++channels;
        }
        if (!t.empty() && t[0] == "Key") {
            CHECK_EQUAL(10, static_cast<int>(t.size()));  // Key value time spantype p1..p6
            ++keys;
        }
    }
    CHECK_EQUAL(9, channels);
    CHECK_EQUAL(7 + 7 + 7, keys);  // y and z keyed per frame; 7 static channels with one key
    // Channel 1 (y): value then time in seconds, linear spans.
    const auto first_y = tokens(l[static_cast<std::size_t>(std::find(l.begin(), l.end(), "Channel 1") - l.begin() + 4)]);
    DOUBLES_EQUAL(want_y(1), std::stod(first_y[1]), 1e-8);
    DOUBLES_EQUAL(1.0 / 30, std::stod(first_y[2]), 1e-9);
    CHECK_EQUAL(std::string("3"), first_y[3]);
}

TEST(Golden, LightWaveEnvelopeNeedsOneChannel) {
    CHECK_FALSE(render_export("lw-envelope", fixture_request(false)).ok());
    ExportRequest one = fixture_request(false);
    one.curve = apply_timing(from_cumulative(one.curve.cumulative), KeyValues{{0}, {7}}, 30, 0).value();
    one.axes = {1};
    auto text = render_export("lw-envelope", one);
    CHECK(text.ok());
    check_golden("curve.env", *text);
    CHECK_EQUAL(std::string("{ Envelope"), lines_of(*text)[0]);
}

TEST(Golden, MayaAnimFollowsTheDevkitReader) {
    const std::string text = render("maya", false);
    check_golden("curve.anim", text);
    int key_lines = 0;
    bool version = false;
    for (const std::string& line : lines_of(text)) {
        if (line.rfind("//", 0) == 0 || line.find_first_of("{}") != std::string::npos) continue;
        CHECK_TEXT(!line.empty() && line.back() == ';', ("no ';' at the end of: " + line).c_str());
        if (line == "animVersion 1.1;") version = true;
        const auto t = tokens(line);
        if (t.size() == 7 && t[2] == "linear") ++key_lines;
    }
    CHECK(version);
    CHECK_EQUAL(14, key_lines);
    STRCMP_CONTAINS("timeUnit ntsc;", text.c_str());  // 30 fps
    STRCMP_CONTAINS("anim translate.translateY translateY Mover 0 1 1;", text.c_str());
    STRCMP_CONTAINS("anim translate.translateZ translateZ Mover 0 1 2;", text.c_str());
}

// animImport converts each linear value from the file's linearUnit to centimetres and,
// without a linearUnit line, reads the values in the scene's UI unit (devkit animFileUtils.cpp,
// readClipboard: resetUnits(); readAnimCurve: conversion = MDistance(1, unit).as(kCentimeters)).
// `linearUnit m` turned a typed 7 into 700 in a default (cm) scene; by default no line is
// written, so the keys land as typed in whatever unit the scene works in.
TEST(Golden, MayaValuesLandInTheScenesUnitAsTyped) {
    const std::string text = render("maya", false);
    CHECK_TEXT(text.find("\nlinearUnit ") == std::string::npos, "a default .anim names no linearUnit (the scene's unit applies)");
    CHECK_TEXT(text.find("linearUnit m;") == std::string::npos, "linearUnit m scales typed values by 100 in a cm scene");
    STRCMP_CONTAINS("timeUnit ntsc;\nangularUnit deg;\n", text.c_str());
    // Asked for, the unit is written and says what the values are.
    for (const std::string& unit : maya_linear_units()) {
        ExportRequest r = fixture_request(false);
        r.maya_linear_unit = unit;
        auto given = render_export("maya", r);
        CHECK(given.ok());
        STRCMP_CONTAINS(("timeUnit ntsc;\nlinearUnit " + unit + ";\nangularUnit deg;\n").c_str(), given->c_str());
    }
}

TEST(Golden, MayaUsesSecondsForRatesWithoutATimeUnit) {
    ExportRequest r = fixture_request(false);
    r.curve.fps = 29.97;
    auto text = render_export("maya", r);
    STRCMP_CONTAINS("timeUnit sec;", text->c_str());
}

TEST(Golden, NukeChanHasIntegerFramesAndSevenColumns) {
    const std::string text = render("chan", false);
    check_golden("curve.chan", text);
    const auto l = lines_of(text);
    CHECK_EQUAL(7, static_cast<int>(l.size()));
    for (int k = 0; k < 7; ++k) {
        const auto t = tokens(l[static_cast<std::size_t>(k)]);
        CHECK_EQUAL(7, static_cast<int>(t.size()));
        CHECK_EQUAL(std::to_string(k), t[0]);
        DOUBLES_EQUAL(0.0, std::stod(t[1]), 0);
        DOUBLES_EQUAL(want_y(k), std::stod(t[2]), 1e-8);
        DOUBLES_EQUAL(want_z(k), std::stod(t[3]), 1e-8);
    }
}

TEST(Golden, HoudiniChanHasOneColumnPerChannel) {
    const std::string text = render("houdini-chan", false);
    check_golden("curve.houdini.chan", text);
    const auto l = lines_of(text);
    CHECK_EQUAL(7, static_cast<int>(l.size()));
    CHECK_EQUAL(2, static_cast<int>(tokens(l[3]).size()));
}

TEST(Golden, UsdaAuthorsTimeCodesPerSecondAndUnits) {
    const std::string text = render("usda", false);
    check_golden("curve.usda", text);
    CHECK_EQUAL(0u, text.find("#usda 1.0\n"));
    STRCMP_CONTAINS("timeCodesPerSecond = 30\n", text.c_str());
    STRCMP_CONTAINS("metersPerUnit = 1\n", text.c_str());
    STRCMP_CONTAINS("double3 xformOp:translate.timeSamples = {", text.c_str());
    STRCMP_CONTAINS("6: (0, 7, -2),", text.c_str());
    STRCMP_CONTAINS("uniform token[] xformOpOrder = [\"xformOp:translate\"]", text.c_str());
}

TEST(Golden, AfterEffectsTextUsesTabsAndCrLf) {
    const std::string text = render("ae", false);
    check_golden("curve.ae.txt", text);
    CHECK_EQUAL(0u, text.find("Adobe After Effects 8.0 Keyframe Data\r\n\r\n\tUnits Per Second\t30\r\n"));
    for (std::size_t i = 0; i < text.size(); ++i)
        if (text[i] == '\n') CHECK(i > 0 && text[i - 1] == '\r');
    // y and z keyed, x not: separated Y Position and Z Position, no X at all.
    STRCMP_CONTAINS("Transform\tY Position\r\n\tFrame\t\t\r\n\t0\t0\t\r\n\t1\t0.35\t\r\n", text.c_str());
    STRCMP_CONTAINS("\t6\t7\t\r\n\r\nTransform\tZ Position\r\n\tFrame\t\t\r\n\t0\t1\t\r\n", text.c_str());
    CHECK(text.find("X Position") == std::string::npos);
    CHECK(text.find("Transform\tPosition") == std::string::npos);
    STRCMP_CONTAINS("\r\n\r\n\r\nEnd of Keyframe Data\r\n", text.c_str());
}

namespace {

ExportRequest request_on_axes(const std::vector<int>& axes) {
    ExportRequest r = fixture_request(false);
    std::vector<double> from, to;
    for (std::size_t c = 0; c < axes.size(); ++c) {
        from.push_back(100.0 * static_cast<double>(c + 1));
        to.push_back(100.0 * static_cast<double>(c + 1) + 50);
    }
    r.curve = apply_timing({0.05, 0.15, 0.3, 0.3, 0.15, 0.05}, KeyValues{from, to}, 30, 0).value();
    r.axes = axes;
    return r;
}

}  // namespace

// One channel used to write Position with the other coordinate 0, so the layer jumped
// to the top (or left) edge of the comp. A coordinate not keyed is not written: the keyed ones
// go into separated X / Y / Z Position; Position (X and Y together) only when both are keyed.
TEST(Golden, AfterEffectsLeavesACoordinateNotKeyedAlone) {
    struct Case {
        std::vector<int> axes;
        std::vector<std::string> blocks;  // "Transform\t<name>" blocks, in order
    };
    const std::vector<Case> cases{
        {{0}, {"X Position"}},
        {{1}, {"Y Position"}},
        {{2}, {"Z Position"}},
        {{0, 2}, {"X Position", "Z Position"}},
        {{0, 1}, {"Position"}},
        {{1, 0, 2}, {"Position"}},
    };
    for (const Case& c : cases) {
        auto text = render_export("ae", request_on_axes(c.axes));
        CHECK(text.ok());
        std::vector<std::string> blocks;
        for (const std::string& line : lines_of(*text))
            if (line.rfind("Transform\t", 0) == 0) blocks.push_back(line.substr(10, line.find('\r') - 10));
        CHECK_EQUAL_TEXT(c.blocks.size(), blocks.size(), text->c_str());
        for (std::size_t i = 0; i < c.blocks.size() && i < blocks.size(); ++i)
            CHECK_EQUAL_TEXT(c.blocks[i], blocks[i], text->c_str());
        if (c.blocks[0] != "Position") {
            CHECK_TEXT(text->find("pixels") == std::string::npos, text->c_str());
            // Each block: its own value column, the channel's values (the first key, then the last).
            for (std::size_t a = 0; a < c.axes.size(); ++a) {
                const std::string v0 = std::to_string(100 * (a + 1)), v1 = std::to_string(100 * (a + 1) + 50);
                STRCMP_CONTAINS(("\tFrame\t\t\r\n\t0\t" + v0 + "\t\r\n").c_str(), text->c_str());
                STRCMP_CONTAINS(("\t6\t" + v1 + "\t\r\n").c_str(), text->c_str());
            }
        }
    }
    // X and Y keyed: both columns are ours, none is a made-up 0.
    auto xy = render_export("ae", request_on_axes({0, 1}));
    STRCMP_CONTAINS("\tFrame\tX pixels\tY pixels\t\r\n\t0\t100\t200\t\r\n", xy->c_str());
}

TEST(Golden, BlenderScriptKeysLocation) {
    check_golden("curve.bpy.py", render("bpy", false));
    const std::string fitted = render("bpy", true);
    check_golden("curve.fit.bpy.py", fitted);
    STRCMP_CONTAINS("FITTED = True", fitted.c_str());
}

TEST(Golden, CsvAndJsonCarryEverySample) {
    const std::string csv = render("csv", false);
    check_golden("curve.csv", csv);
    const auto l = lines_of(csv);
    CHECK_EQUAL(std::string("frame,seconds,P,y,z"), l[0]);
    CHECK_EQUAL(8, static_cast<int>(l.size()));
    const std::string json_text = render("json", true);
    check_golden("curve.fit.json", json_text);
    const auto j = nlohmann::json::parse(json_text);
    CHECK_EQUAL(7, static_cast<int>(j["samples"].size()));
    DOUBLES_EQUAL(want_y(3), j["samples"][3]["values"][0].get<double>(), 1e-12);
    CHECK(j["fit"]["max_error"].get<double>() <= 1e-3);
}

TEST(Golden, FormatsWithoutTangentsRefuseFittedKeys) {
    for (const char* f : {"chan", "mot", "maya", "usda", "ae", "csv"})
        CHECK_FALSE(render_export(f, fixture_request(true)).ok());
}

// tinygltf (a reader nobody here wrote) loads our glTF and gets the values back.
TEST(Golden, GltfReadsBackThroughTinygltf) {
    for (const bool fitted : {false, true}) {
        const std::string text = render("gltf", fitted);
        check_golden(fitted ? "curve.fit.gltf" : "curve.gltf", text);
        tinygltf::TinyGLTF loader;
        tinygltf::Model m;
        std::string err, warn;
        CHECK_TEXT(loader.LoadASCIIFromString(&m, &err, &warn, text.data(), static_cast<unsigned>(text.size()), ""),
                   err.c_str());
        CHECK_EQUAL(1, static_cast<int>(m.animations.size()));
        const auto& sampler = m.animations[0].samplers[0];
        CHECK_EQUAL(std::string(fitted ? "CUBICSPLINE" : "LINEAR"), sampler.interpolation);
        const auto& in = m.accessors[static_cast<std::size_t>(sampler.input)];
        const auto& out = m.accessors[static_cast<std::size_t>(sampler.output)];
        CHECK_EQUAL(TINYGLTF_TYPE_VEC3, out.type);
        CHECK_EQUAL(static_cast<int>(in.count) * (fitted ? 3 : 1), static_cast<int>(out.count));
        CHECK(!in.minValues.empty() && !in.maxValues.empty());
        const auto* times = reinterpret_cast<const float*>(
            m.buffers[0].data.data() + m.bufferViews[static_cast<std::size_t>(in.bufferView)].byteOffset);
        const auto* values = reinterpret_cast<const float*>(
            m.buffers[0].data.data() + m.bufferViews[static_cast<std::size_t>(out.bufferView)].byteOffset);
        DOUBLES_EQUAL(in.maxValues[0], times[in.count - 1], 0);
        if (!fitted) {
            for (int k = 0; k < 7; ++k) {
                DOUBLES_EQUAL(k / 30.0, times[k], 1e-7);
                DOUBLES_EQUAL(0.0, values[3 * k], 0);
                DOUBLES_EQUAL(want_y(k), values[3 * k + 1], 1e-6);
                DOUBLES_EQUAL(want_z(k), values[3 * k + 2], 1e-6);
            }
        } else {
            DOUBLES_EQUAL(7.0, values[9 * (in.count - 1) + 3 + 1], 0);  // last key's value, y
        }
    }
    check_golden("curve.glb", render("glb", false));
}

// ---- Eased keys (docs/exports.md, "Into an existing shot") ---------------------------------

namespace {

std::string render_eased(const std::string& format, const ExportRequest& r) {
    auto text = render_export(format, r);
    CHECK_TEXT(text.ok(), text.ok() ? "" : text.error().message.c_str());
    return text.ok() ? *text : std::string();
}

// The eased curve of a Maya .anim channel as Maya would evaluate it: the key lines' weighted
// fixed tangents turned back into Bezier handles (control point = key -/+ tangent / 3).
EasedFit maya_curve(const std::string& text, std::size_t channel) {
    EasedFit fit;
    std::size_t seen = 0;
    bool inside = false;
    for (const std::string& line : lines_of(text)) {
        if (line.rfind("anim ", 0) == 0) inside = seen++ == channel;
        const auto t = tokens(line);
        if (!inside || t.size() != 11 || t[2] != "fixed") continue;
        auto handle = [](const std::string& angle, const std::string& weight, double& frames, double& slope) {
            const double a = std::stod(angle) * 3.14159265358979323846 / 180, w = std::stod(weight);
            frames = w * std::cos(a) / 3;
            slope = std::tan(a);
        };
        EasedKey k;
        k.frame = std::stod(t[0]);
        k.value = std::stod(t[1]);
        handle(t[7], t[8], k.in_frames, k.in_slope);
        handle(t[9], t[10], k.out_frames, k.out_slope);
        fit.keys.push_back(k);
    }
    return fit;
}

}  // namespace

TEST(Golden, EasedKeysAreOneBezierWhereItFitsElseTheFewestThatDo) {
    // An easeInOutCubic-like CSS curve fits one span exactly: two keys.
    std::vector<double> one;
    const CubicBezier b{0.42, 0, 0.58, 1};
    for (int k = 0; k <= 30; ++k) one.push_back(evaluate(b, k / 30.0));
    const EasedFit single = fit_eased_keys(one, 1e-3, HandleLength::free);
    CHECK(single.one_bezier);
    CHECK_EQUAL(2, static_cast<int>(single.keys.size()));
    CHECK(single.max_error <= 1e-3);
    DOUBLES_EQUAL(0.42 * 30, single.keys[0].out_frames, 0.3);
    // glTF's handles sit at 1/3 of the span, which this ease is not: more keys, same tolerance.
    const EasedFit thirds = fit_eased_keys(one, 1e-3, HandleLength::third_of_span);
    CHECK_FALSE(thirds.one_bezier);
    CHECK(thirds.keys.size() > 2);
    CHECK(thirds.within_tolerance);
    for (const EasedKey& k : thirds.keys)
        if (k.frame > 0) DOUBLES_EQUAL(k.in_frames * 3, k.frame - thirds.keys[0].frame, k.frame);
    // Every frame of both within tolerance, as the readers evaluate them.
    for (int k = 0; k <= 30; ++k) {
        DOUBLES_EQUAL(one[static_cast<std::size_t>(k)], evaluate_eased(single, k), 1e-3);
        DOUBLES_EQUAL(one[static_cast<std::size_t>(k)], evaluate_eased(thirds, k), 1e-3);
    }
    // The overshooting move keeps its dip and its overshoot (no slope pinned at 0).
    const ExportRequest back = overshoot_request(HandleLength::free);
    CHECK(back.eased->within_tolerance);
    double lo = 1, hi = 0;
    for (int k = 0; k <= back.curve.frames(); ++k) {
        lo = std::min(lo, evaluate_eased(*back.eased, k));
        hi = std::max(hi, evaluate_eased(*back.eased, k));
    }
    CHECK(lo < -0.05);
    CHECK(hi > 1.05);
}

TEST(Golden, EasedKeysInEveryPackageThatCarriesHandles) {
    const ExportRequest r = eased_request(HandleLength::free);
    CHECK(r.eased->within_tolerance);
    const std::string bpy = render_eased("bpy", r), maya = render_eased("maya", r), json_text = render_eased("json", r);
    check_golden("curve.eased.bpy.py", bpy);
    check_golden("curve.eased.anim", maya);
    check_golden("curve.eased.json", json_text);
    STRCMP_CONTAINS("FITTED = True", bpy.c_str());
    STRCMP_CONTAINS("ALIGNED = [", bpy.c_str());
    // Maya: weighted fixed tangents; the curve they make is ours at every frame.
    STRCMP_CONTAINS("weighted 1;", maya.c_str());
    for (std::size_t c = 0; c < 2; ++c) {
        const EasedFit got = maya_curve(maya, c);
        CHECK_EQUAL(r.eased->keys.size(), got.keys.size());
        for (int k = 0; k <= r.curve.frames(); ++k)
            DOUBLES_EQUAL_TEXT(r.curve.values[static_cast<std::size_t>(k)][c], evaluate_eased(got, k),
                               1e-3 * 7 + 1e-6, ("maya channel " + std::to_string(c) + " frame " + std::to_string(k)).c_str());
    }
    const auto j = nlohmann::json::parse(json_text);
    CHECK_EQUAL(r.eased->keys.size(), j["eased"]["keys"].size());
    CHECK(j["eased"]["max_error"].get<double>() <= 1e-3);
    DOUBLES_EQUAL(7.0, j["eased"]["keys"].back()["values"][0].get<double>(), 0);
}

TEST(Golden, EasedGltfIsCubicSplineOfTheSameCurve) {
    const ExportRequest r = eased_request(HandleLength::third_of_span);
    const std::string text = render_eased("gltf", r);
    check_golden("curve.eased.gltf", text);
    tinygltf::TinyGLTF loader;
    tinygltf::Model m;
    std::string err, warn;
    CHECK_TEXT(loader.LoadASCIIFromString(&m, &err, &warn, text.data(), static_cast<unsigned>(text.size()), ""),
               err.c_str());
    const auto& sampler = m.animations[0].samplers[0];
    CHECK_EQUAL(std::string("CUBICSPLINE"), sampler.interpolation);
    const auto& in = m.accessors[static_cast<std::size_t>(sampler.input)];
    const auto& out = m.accessors[static_cast<std::size_t>(sampler.output)];
    const auto* t = reinterpret_cast<const float*>(m.buffers[0].data.data() +
                                                   m.bufferViews[static_cast<std::size_t>(in.bufferView)].byteOffset);
    const auto* v = reinterpret_cast<const float*>(m.buffers[0].data.data() +
                                                   m.bufferViews[static_cast<std::size_t>(out.bufferView)].byteOffset);
    // The spec's CUBICSPLINE formula (Appendix C) at every frame: (a_k, v_k, b_k) per key, tangents
    // scaled by the key interval td.
    for (int f = 0; f <= r.curve.frames(); ++f) {
        const double time = f / r.curve.fps;
        std::size_t k = 0;
        while (k + 2 < in.count && time >= t[k + 1]) ++k;
        const double td = t[k + 1] - t[k], u = std::clamp((time - t[k]) / td, 0.0, 1.0);
        const double u2 = u * u, u3 = u2 * u;
        for (int axis = 1; axis <= 2; ++axis) {
            const double vk = v[9 * k + 3 + axis], bk = v[9 * k + 6 + axis];
            const double ak1 = v[9 * (k + 1) + axis], vk1 = v[9 * (k + 1) + 3 + axis];
            const double p = (2 * u3 - 3 * u2 + 1) * vk + td * (u3 - 2 * u2 + u) * bk + (-2 * u3 + 3 * u2) * vk1 +
                             td * (u3 - u2) * ak1;
            DOUBLES_EQUAL_TEXT(r.curve.values[static_cast<std::size_t>(f)][static_cast<std::size_t>(axis - 1)], p,
                               1e-3 * 7 + 1e-5, ("glTF frame " + std::to_string(f)).c_str());
        }
    }
}

TEST(Golden, FormatsWithoutTangentsRefuseEasedKeys) {
    for (const char* f : {"chan", "houdini-chan", "mot", "usda", "ae", "csv"}) {
        auto text = render_export(f, eased_request(HandleLength::free));
        CHECK_FALSE(text.ok());
        STRCMP_CONTAINS("takes baked keys only", text.error().message.c_str());
    }
    STRCMP_CONTAINS("no ease fields", render_export("ae", eased_request(HandleLength::free)).error().message.c_str());
}

// Values below 0 and above 1 of the move survive in every format.
TEST(Golden, AnOvershootingMoveSurvivesInEveryFormat) {
    for (const ExportFormat& f : export_formats()) {
        const bool eased = f.eased_handles.has_value();
        const ExportRequest r = overshoot_request(f.eased_handles);
        auto text = render_export(f.name, r);
        CHECK_TEXT(text.ok(), (f.name + ": " + (text.ok() ? "" : text.error().message)).c_str());
        if (f.name == "glb" || !text.ok()) continue;
        if (!eased) {
            // The dip below 0 (x = 2 P_k): the lowest baked value is written as it is.
            double lowest = 0;
            for (const auto& row : r.curve.values) lowest = std::min(lowest, row[0]);
            CHECK_TEXT(lowest < -0.1, f.name.c_str());
        }
        bool negative = false;  // a number below 0 written somewhere (a value, or a handle's slope)
        for (std::size_t i = 1; i + 1 < text->size(); ++i)
            negative = negative || ((*text)[i] == '-' && std::isdigit(static_cast<unsigned char>((*text)[i + 1])) &&
                                    std::string(" \t\n(,:").find((*text)[i - 1]) != std::string::npos);
        CHECK_TEXT(negative || f.name == "gltf", (f.name + " lost the negative values").c_str());
    }
    check_golden("overshoot.eased.bpy.py", render_eased("bpy", overshoot_request(HandleLength::free)));
}

// ---- --channel ------------------------------------------------------------------------------

TEST(Golden, ChannelNamesWhatTheKeysDrive) {
    auto ok = [](const std::string& text, const std::optional<std::string>& axis, int n) {
        auto c = parse_channel(text, axis, n);
        CHECK_TEXT(c.ok(), (text + ": " + (c.ok() ? "" : c.error().message)).c_str());
        return c.ok() ? *c : ChannelChoice{};
    };
    CHECK(ok("location", std::nullopt, 2).axes == std::vector<int>({0, 1}));
    CHECK(ok("rotation.z", std::nullopt, 1).axes == std::vector<int>({2}));
    CHECK(ok("rotation.z", std::nullopt, 1).target.property == ChannelTarget::Property::rotation);
    CHECK(ok("scale", std::nullopt, 3).target.property == ChannelTarget::Property::scale);
    CHECK(ok("translate", std::string("z"), 1).axes == std::vector<int>({2}));
    CHECK_EQUAL(std::string("influence"), ok("influence", std::nullopt, 1).target.custom_name);
    for (const auto& [text, axis, n, why] : std::vector<std::tuple<std::string, std::optional<std::string>, int, std::string>>{
             {"rotation.w", std::nullopt, 1, "must be x, y or z"},
             {"rotation.z", std::string("z"), 1, "leave out --axis"},
             {"rotation.z", std::nullopt, 2, "is one component"},
             {"scale", std::nullopt, 1, "uniform scale"},
             {"my prop", std::nullopt, 1, "is not a channel"},
             {"foo.bar", std::nullopt, 1, "is not a channel"},
             {"", std::nullopt, 1, "is not a channel"},
             {"influence", std::nullopt, 2, "takes one value"},
             {"influence", std::string("x"), 1, "--axis does not apply"},
         }) {
        auto c = parse_channel(text, axis, n);
        CHECK_FALSE_TEXT(c.ok(), text.c_str());
        if (!c.ok()) STRCMP_CONTAINS(why.c_str(), c.error().message.c_str());
    }
}

namespace {

ExportRequest on_channel(const std::string& channel, double from, double to) {
    ExportRequest r = fixture_request(false);
    r.curve = apply_timing({0.05, 0.15, 0.3, 0.3, 0.15, 0.05}, KeyValues{{from}, {to}}, 30, 0).value();
    auto c = parse_channel(channel, std::nullopt, 1);
    CHECK(c.ok());
    r.target = c->target;
    r.axes = c->axes;
    return r;
}

}  // namespace

TEST(Golden, EveryFormatWritesTheChannelOrSaysWhyNot) {
    const ExportRequest rot = on_channel("rotation.z", 0, 90);
    // Blender: rotation_euler[2] in radians.
    const std::string bpy = render_eased("bpy", rot);
    STRCMP_CONTAINS("fcurves.find(\"rotation_euler\", index=index)", bpy.c_str());
    STRCMP_CONTAINS("(6, 1.5707963267948966)", bpy.c_str());
    STRCMP_CONTAINS("anim rotate.rotateZ rotateZ Mover 0 1 2;\nanimData {\n  input time;\n  output angular;",
                    render_eased("maya", rot).c_str());
    STRCMP_CONTAINS("double3 xformOp:rotateXYZ.timeSamples", render_eased("usda", rot).c_str());
    STRCMP_CONTAINS("Transform\tRotation\r\n\tFrame\tdegrees\t\r\n", render_eased("ae", rot).c_str());
    STRCMP_CONTAINS("6\t0\t0\t0\t0\t0\t90\n", render_eased("chan", rot).c_str());
    STRCMP_CONTAINS("\"rotation.z\"", render_eased("json", rot).c_str());
    // LightWave: bank (channel 5) in radians.
    const std::string mot = render_eased("mot", rot);
    STRCMP_CONTAINS("Channel 5\n{ Envelope\n  7\n  Key 0 0 3", mot.c_str());
    STRCMP_CONTAINS("Key 1.57079633 0.2 3", mot.c_str());
    // glTF: a quaternion about z; at 90 degrees (0, 0, sin 45, cos 45).
    const std::string gltf = render_eased("gltf", rot);
    STRCMP_CONTAINS("\"path\": \"rotation\"", gltf.c_str());
    ExportRequest eased_rot = rot;
    eased_rot.eased = fit_eased_keys(rot.curve.cumulative, 1e-3, HandleLength::third_of_span);
    STRCMP_CONTAINS("quaternions", render_export("gltf", eased_rot).error().message.c_str());

    const ExportRequest sc = on_channel("scale.y", 1, 2);
    STRCMP_CONTAINS("\"path\": \"scale\"", render_eased("gltf", sc).c_str());
    STRCMP_CONTAINS("Transform\tScale\r\n\tFrame\tX percent\tY percent\t\r\n\t0\t100\t1\t\r\n",
                    render_eased("ae", sc).c_str());
    STRCMP_CONTAINS("6: (1, 2, 1),", render_eased("usda", sc).c_str());
    STRCMP_CONTAINS("Channel 7\n{ Envelope\n  7\n", render_eased("mot", sc).c_str());
    STRCMP_CONTAINS("the Nuke .chan holds translation and rotation only", render_export("chan", sc).error().message.c_str());

    const ExportRequest custom = on_channel("influence", 0, 1);
    const std::string cbpy = render_eased("bpy", custom);
    STRCMP_CONTAINS("fcurves.find(\"[\\\"influence\\\"]\", index=index)", cbpy.c_str());
    STRCMP_CONTAINS("if \"influence\" not in ob:\n    ob[\"influence\"] = float(CHANNELS[0][1][0][1])\n", cbpy.c_str());
    STRCMP_CONTAINS("anim influence influence Mover 0 1 0;\nanimData {\n  input time;\n  output unitless;",
                    render_eased("maya", custom).c_str());
    STRCMP_CONTAINS("custom double influence.timeSamples", render_eased("usda", custom).c_str());
    for (const char* f : {"gltf", "glb", "chan", "mot", "ae"}) {
        auto refused = render_export(f, custom);
        CHECK_FALSE_TEXT(refused.ok(), f);
    }
    STRCMP_CONTAINS("cannot be carried", render_export("gltf", custom).error().message.c_str());
    // The default, location, writes what it always did.
    CHECK_EQUAL(read_file(golden_path("curve.bpy.py")), render("bpy", false));
}

// ---- After Effects script (ae-jsx): eased keys as influence and speed ---------------------

namespace {

// What After Effects plays through the script's keys of each channel, against `easecam apply`'s
// baked values (within the fit's tolerance) and against the eased curve (exactly).
void check_ae_script_plays(const ExportRequest& r, const std::string& script, const std::string& what) {
    const auto channels = easecam::host::testing::ae_jsx_channels(script);
    CHECK_EQUAL_TEXT(static_cast<std::size_t>(r.curve.channels()), channels.size(), what.c_str());
    for (std::size_t c = 0; c < channels.size(); ++c) {
        const double range = std::abs(r.curve.keys.to[c] - r.curve.keys.from[c]);
        CHECK_EQUAL_TEXT(r.eased->keys.size(), channels[c].size(), what.c_str());
        const EasedFit played = easecam::host::testing::ae_curve(channels[c], r.curve.fps);
        for (int k = 0; k <= r.curve.frames(); ++k) {
            const std::string where = what + " channel " + std::to_string(c) + " frame " + std::to_string(k);
            const double got = evaluate_eased(played, r.curve.start_frame + k);
            DOUBLES_EQUAL_TEXT(r.curve.values[static_cast<std::size_t>(k)][c], got, r.eased->tolerance * range + 1e-9,
                               where.c_str());
            const double eased = r.curve.keys.from[c] + (r.curve.keys.to[c] - r.curve.keys.from[c]) *
                                                            evaluate_eased(*r.eased, k);
            DOUBLES_EQUAL_TEXT(eased, got, 1e-9 * (1 + range), where.c_str());
        }
    }
}

}  // namespace

TEST(Golden, AfterEffectsEaseIsInfluenceAndSpeed) {
    // A 10-frame handle along 0.5 units a frame, in a 30-frame segment at 24 fps.
    const AeEase e = ae_ease(10, 0.5, 30, 24);
    DOUBLES_EQUAL(12.0, e.speed, 1e-12);
    DOUBLES_EQUAL(100.0 / 3, e.influence, 1e-12);
    DOUBLES_EQUAL(0.1, ae_ease(0, 0, 30, 24).influence, 0);      // AE's least influence
    DOUBLES_EQUAL(100.0, ae_ease(40, 0, 30, 24).influence, 0);   // and its most
    DOUBLES_EQUAL(100.0 / 3, ae_ease(5, 1, 0, 24).influence, 0); // no segment on that side
}

TEST(Golden, AfterEffectsScriptCarriesEasedKeys) {
    const ExportRequest r = eased_request(HandleLength::free);
    const std::string text = render_eased("ae-jsx", r);
    check_golden("curve.eased.ae.jsx", text);
    check_ae_script_plays(r, text, "curve.eased.ae.jsx");
    for (const char* call : {"setValueAtTime(", "setTemporalEaseAtKey(", "new KeyframeEase(", "setInterpolationTypeAtKey(",
                             "KeyframeInterpolationType.BEZIER", "app.beginUndoGroup(", "comp.selectedLayers[0]"})
        STRCMP_CONTAINS(call, text.c_str());
    // The comp is read, never set.
    for (const char* set : {"frameRate =", "duration =", "workArea", "displayStartTime ="})
        CHECK_TEXT(text.find(set) == std::string::npos, set);
    // The overshooting move keeps its dip and overshoot: negative speeds, values below 0.
    const ExportRequest back = overshoot_request(HandleLength::free);
    const std::string overshoot = render_eased("ae-jsx", back);
    check_ae_script_plays(back, overshoot, "overshoot");
    bool negative_speed = false;
    for (const auto& ch : easecam::host::testing::ae_jsx_channels(overshoot))
        for (const auto& k : ch) negative_speed = negative_speed || k.out.speed < 0 || k.in.speed < 0;
    CHECK(negative_speed);
    // Rotation and scale go to their properties; a custom property and fitted keys are refused.
    const std::string rotation = render_eased("ae-jsx", on_channel("rotation.z", 0, 90));
    STRCMP_CONTAINS("target: \"rotation\"", rotation.c_str());
    STRCMP_CONTAINS("\"ADBE Rotate Z\"", rotation.c_str());
    STRCMP_CONTAINS("the After Effects script keys a layer's Position, Rotation or Scale only",
                    render_export("ae-jsx", on_channel("influence", 0, 1)).error().message.c_str());
    STRCMP_CONTAINS("takes baked or eased keys", render_export("ae-jsx", fixture_request(true)).error().message.c_str());
}

TEST(Golden, AfterEffectsScriptCarriesBakedKeys) {
    const ExportRequest r = fixture_request(false);
    const std::string text = render("ae-jsx", false);
    check_golden("curve.ae.jsx", text);
    STRCMP_CONTAINS("eased: false", text.c_str());
    const auto channels = easecam::host::testing::ae_jsx_channels(text);
    CHECK_EQUAL(2u, channels.size());
    for (std::size_t c = 0; c < channels.size(); ++c) {
        CHECK_EQUAL(static_cast<std::size_t>(r.curve.samples()), channels[c].size());
        for (int k = 0; k < r.curve.samples() && k < static_cast<int>(channels[c].size()); ++k) {
            DOUBLES_EQUAL(r.curve.frame(k), channels[c][static_cast<std::size_t>(k)].frame, 0);
            DOUBLES_EQUAL(r.curve.values[static_cast<std::size_t>(k)][c], channels[c][static_cast<std::size_t>(k)].value, 0);
        }
    }
}
