// easecamd's configuration parser: defaults, every form of value, and refusals that name file,
// line and reason; docs/configuration.md documents every key.
#include <fstream>
#include <sstream>
#include <string>

#include "config.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;
using namespace easecam::firmware;

namespace {

bool has(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

}  // namespace

TEST_GROUP(FirmwareConfig){};

TEST(FirmwareConfig, DefaultsAreValid) {
    Config c;
    CHECK(check_config(c).ok());
    auto parsed = parse_config("", "empty.conf");
    CHECK(parsed.ok());
    CHECK(parsed->camera.backend == CameraBackend::kV4l2);
    CHECK_EQUAL(160, parsed->camera.width);
}

TEST(FirmwareConfig, ParsesEveryKindOfValue) {
    const char* text =
        "# easecamd.conf\n"
        "[camera]\n"
        "backend = recorded\n"
        "frames = /data/take.y4m   # a recording\n"
        "size = 320x240\n"
        "fps = 30000/1001\n"
        "drop = 4,9\n"
        "stall = 10:250\n"
        "realtime = yes\n"
        "\n"
        "[take]\n"
        "max_seconds = 12\n"
        "long_press_ms = 2000\n"
        "[analysis]\n"
        "window = 64x48\n"
        "offset = 0.35\n"
        "nbhd = 7x7x5\n"
        "region = full_frame\n"
        "illumination = none\n"
        "[button]\n"
        "chip = gpiochip4\n"
        "line = 22\n"
        "active_low = false\n"
        "[led]\n"
        "backend = sim\n"
        "[store]\n"
        "path = /srv/takes\n"
        "budget_mb = 2048\n"
        "[link]\n"
        "backend = pty\n"
        "symlink = /run/easecam-link\n"
        "[log]\n"
        "level = debug\n";
    auto c = parse_config(text, "e.conf");
    CHECK_TRUE_TEXT(c.ok(), c.ok() ? "" : c.error().message.c_str());
    CHECK(c->camera.backend == CameraBackend::kRecorded);
    STRCMP_EQUAL("/data/take.y4m", c->camera.frames.c_str());
    CHECK_EQUAL(320, c->camera.width);
    CHECK_EQUAL(30000, c->camera.fps_num);
    CHECK_EQUAL(1001, c->camera.fps_den);
    CHECK_EQUAL(2u, c->camera.drop.size());
    CHECK_EQUAL(250, c->camera.stall[0].ms);
    CHECK_TRUE(c->camera.realtime);
    CHECK_EQUAL(12, c->take.max_seconds);
    CHECK_EQUAL(64, c->analysis.engine.tracker.window_w);
    CHECK_TRUE(c->analysis.offset_given);
    CHECK_EQUAL(90, c->analysis.offset_q8);  // 0.35 x 256 rounded
    CHECK_EQUAL(7, c->analysis.engine.flow.nbhd_l);
    CHECK(c->analysis.engine.tracker.mode == algo::RegionMode::kFullFrame);
    CHECK(c->analysis.engine.flow.illumination == algo::Illumination::kNone);
    STRCMP_EQUAL("gpiochip4", c->button.line.chip.c_str());
    CHECK_EQUAL(22u, c->button.line.offset);
    CHECK_FALSE(c->button.line.active_low);
    CHECK(c->led.backend == LedBackend::kSim);
    CHECK_EQUAL(2048u, c->store.budget_mb);
    CHECK(c->link.backend == LinkBackend::kPty);
    CHECK(c->log_level == log::Level::kDebug);
    // The effective values print back in the same words.
    const auto j = config_to_json(c.value());
    STRCMP_EQUAL("30000/1001", j["camera.fps"].get<std::string>().c_str());
    STRCMP_EQUAL("320x240", j["camera.size"].get<std::string>().c_str());
    STRCMP_EQUAL("0.351562", j["analysis.offset"].get<std::string>().c_str());
    STRCMP_EQUAL("10:250", j["camera.stall"].get<std::string>().c_str());
}

TEST(FirmwareConfig, EveryErrorNamesFileLineAndReason) {
    const char* text =
        "[camera]\n"
        "size = 161x120\n"          // 2: odd
        "fps = fast\n"              // 3
        "colour = red\n"            // 4: unknown key
        "[camera]\n"
        "size = 160x120\n"          // 6: fine, but size was set on line 2 already
        "[lens]\n"
        "focus = 3\n"               // 8: unknown section
        "[button]\n"
        "active_low = maybe\n"      // 10
        "line = -1\n";              // 11
    auto c = parse_config(text, "/etc/easecam.conf");
    CHECK_FALSE(c.ok());
    const std::string& m = c.error().message;
    CHECK(has(m, "/etc/easecam.conf:2: camera.size must be WIDTHxHEIGHT"));
    CHECK(has(m, "/etc/easecam.conf:3: camera.fps must be a frame rate"));
    CHECK(has(m, "/etc/easecam.conf:4: unknown key 'colour' in [camera]"));
    CHECK(has(m, "/etc/easecam.conf:6: 'camera.size' is set twice (first on line 2)"));
    CHECK(has(m, "/etc/easecam.conf:8: unknown section [lens]"));
    CHECK(has(m, "/etc/easecam.conf:10: button.active_low must be true or false, not 'maybe'"));
    CHECK(has(m, "/etc/easecam.conf:11: button.line must be an integer from 0 to 1023, not '-1'"));
}

TEST(FirmwareConfig, SyntaxErrorsAndCombinations) {
    auto a = parse_config("[camera\nsize = 160x120\n", "a.conf");
    CHECK_FALSE(a.ok());
    CHECK(has(a.error().message, "a.conf:1: syntax error"));
    auto b = parse_config("size = 160x120\n", "b.conf");
    CHECK_FALSE(b.ok());
    CHECK(has(b.error().message, "b.conf:1: 'size' is outside any [section]"));
    auto c = parse_config("[camera]\nbackend = recorded\n", "c.conf");
    CHECK_FALSE(c.ok());
    CHECK(has(c.error().message, "c.conf: camera.backend = recorded needs camera.frames"));
    auto d = parse_config("[button]\nline = 27\n[led]\nline = 27\n", "d.conf");
    CHECK_FALSE(d.ok());
    CHECK(has(d.error().message, "same GPIO line"));
    auto e = parse_config("[analysis]\nwindow = 400x400\n", "e.conf");
    CHECK_FALSE(e.ok());
    CHECK(has(e.error().message, "[analysis]"));
    auto f = parse_config("[camera]\nsize = " + std::string(300, '1') + "\n", "f.conf");
    CHECK_FALSE(f.ok());
    CHECK(has(f.error().message, "f.conf:2: line too long"));
}

TEST(FirmwareConfig, ApplySettingIsTheOneSetter) {
    Config c;
    CHECK(apply_setting(c, "camera.fps", "60").ok());
    CHECK_EQUAL(60, c.camera.fps_num);
    auto bad = apply_setting(c, "camera.fsp", "60");
    CHECK_FALSE(bad.ok());
    CHECK(has(bad.error().message, "unknown key 'camera.fsp'"));
    CHECK_FALSE(apply_setting(c, "link.baud", "12345").ok());
    CHECK_FALSE(apply_setting(c, "analysis.offset", "-1").ok());
    CHECK(apply_setting(c, "analysis.offset", "auto").ok());
    CHECK_FALSE(c.analysis.offset_given);
}

TEST(FirmwareConfig, EveryKeyIsDocumented) {
    std::ifstream in(std::string(EASECAM_SOURCE_DIR) + "/docs/configuration.md");
    CHECK_TRUE_TEXT(in.good(), "docs/configuration.md is missing");
    std::stringstream s;
    s << in.rdbuf();
    const std::string doc = s.str();
    const auto keys = config_keys();
    CHECK(keys.size() > 30);
    for (const std::string& key : keys) {
        const std::string name = key.substr(key.find('.') + 1);
        const std::string section = "[" + key.substr(0, key.find('.')) + "]";
        CHECK_TRUE_TEXT(has(doc, "`" + name + "`") && has(doc, section), ("undocumented key " + key).c_str());
    }
    CHECK_EQUAL(keys.size(), config_to_json(Config{}).size());
}
