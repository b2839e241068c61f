// easecamd's configuration parser: defaults, every form of value, and refusals that name file,
// line and reason; docs/configuration.md documents every key.
#include <unistd.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "config.h"
#include "easecam/common/fd.h"
#include "support/scratch_dir.h"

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

TEST(FirmwareConfig, FlowEvaluationAndThreads) {
    Config c;
    CHECK(c.analysis.engine.flow.evaluation == algo::FlowEvaluation::kPatch);
    CHECK_EQUAL(0, c.analysis_threads);
    auto parsed = parse_config("[analysis]\nflow = dense\nthreads = 3\n", "t.conf");
    CHECK_TRUE_TEXT(parsed.ok(), parsed.ok() ? "" : parsed.error().message.c_str());
    CHECK(parsed->analysis.engine.flow.evaluation == algo::FlowEvaluation::kDense);
    CHECK_EQUAL(3, parsed->analysis_threads);
    // The take's stored config says both.
    const nlohmann::json j = config_to_json(parsed.value());
    CHECK_EQUAL(std::string("dense"), j["analysis.flow"].get<std::string>());
    CHECK_EQUAL(std::string("3"), j["analysis.threads"].get<std::string>());
    CHECK(config_apply("analysis.threads") == ConfigApply::kRestart);
    CHECK(config_apply("analysis.flow") == ConfigApply::kNextTake);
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

// ---- changes over the link: ConfigStack (docs/configuration.md, "Changes over the link") ----

TEST_GROUP(ConfigChanges) {
    std::unique_ptr<easecam::test::ScratchDir> dir;
    std::string conf, settings, conf_text;
    std::string file_errors;
    Config partial;
    void setup() override {
        dir = std::make_unique<easecam::test::ScratchDir>("easecam-config-set");
        conf = *dir / "easecamd.conf";
        settings = *dir / "easecamd-settings.conf";
        conf_text = "# the administrator's file\n[take]\nmax_seconds = 30\n[store]\npath = " + (*dir / "takes") + "\n";
        easecam::test::spit(conf, conf_text);
    }
    ConfigStack stack(std::vector<Setting> overrides = {}) {
        auto s = ConfigStack::assemble({}, conf, overrides, file_errors, partial);
        CHECK_TRUE_TEXT(s.ok(), s.ok() ? "" : s.error().message.c_str());
        return std::move(s.value());
    }
    // What a change would do, saved as easecamd saves it.
    void save(ConfigStack& st, const ConfigChange& ch) {
        CHECK_TRUE_TEXT(ch.refusal == ConfigRefusal::kNone, ch.message.c_str());
        CHECK(write_file_atomic(st.settings_path(), ch.settings_text).ok());
        st.accept(ch);
    }
};

TEST(ConfigChanges, TheSettingsFileSitsBesideTheStore) {
    auto st = stack();
    CHECK_EQUAL(settings, st.settings_path());
    CHECK_EQUAL(std::string("/var/lib/easecam/easecamd-settings.conf"), settings_path_for(Config{}));
    Config none;
    none.settings_file = "none";
    CHECK(settings_path_for(none).empty());
}

TEST(ConfigChanges, AGoodValueIsSavedAndReadBackAtTheNextStart) {
    auto st = stack();
    const ConfigChange ch = st.change("take.max_seconds", "20");
    CHECK(ch.apply == ConfigApply::kNextTake);
    CHECK_EQUAL(std::string("20"), ch.value);
    CHECK_EQUAL(20, ch.config.take.max_seconds);
    save(st, ch);
    const ConfigChange b = st.change("camera.realtime", "yes");  // stored in its canonical form
    CHECK_EQUAL(std::string("true"), b.value);
    CHECK(b.apply == ConfigApply::kRestart);
    save(st, b);
    save(st, st.change("log.level", "debug"));
    CHECK(st.change("log.level", "debug").apply == ConfigApply::kNow);
    // a later change of the same key replaces it
    save(st, st.change("take.max_seconds", "25"));
    const std::string text = easecam::test::slurp(settings);
    CHECK(has(text, "[take]\nmax_seconds = 25\n"));
    CHECK(has(text, "[camera]\nrealtime = true\n"));
    CHECK_FALSE(has(text, "max_seconds = 20"));
    // The administrator's file is never rewritten. (It used to be searched for "25", which the
    // scratch folder's random name in it held now and then.)
    CHECK_EQUAL(conf_text, easecam::test::slurp(conf));
    // the next start reads them back, over the configuration file
    auto again = stack();
    CHECK_EQUAL(25, again.config().take.max_seconds);
    CHECK(again.config().camera.realtime);
    CHECK(again.config().log_level == log::Level::kDebug);
    // and the command line still wins over both
    auto cli = stack({{"take.max_seconds", "40", "--set take.max_seconds=40"}});
    CHECK_EQUAL(40, cli.config().take.max_seconds);
}

TEST(ConfigChanges, BadValuesGetTheFilesMessage) {
    auto st = stack();
    const ConfigChange bad = st.change("take.max_seconds", "0");
    CHECK(bad.refusal == ConfigRefusal::kBadValue);
    // the same words a configuration file gets for the same line
    auto file = parse_config("[take]\nmax_seconds = 0\n", "f.conf");
    CHECK_FALSE(file.ok());
    CHECK(has(file.error().message, bad.message));
    CHECK_EQUAL(std::string("take.max_seconds must be an integer from 1 to 600, not '0'"), bad.message);
    CHECK(st.change("camera.fsp", "60").refusal == ConfigRefusal::kUnknownKey);
    CHECK(has(st.change("camera.fsp", "60").message, "camera.fsp"));
    CHECK(st.change("log.level", "debug\n[link]").refusal == ConfigRefusal::kBadValue);
    CHECK(st.change("log.level", " debug").refusal == ConfigRefusal::kBadValue);
    // combinations are checked as at start-up
    const ConfigChange big = st.change("analysis.window", "400x400");
    CHECK(big.refusal == ConfigRefusal::kBadValue);
    CHECK_TRUE_TEXT(has(big.message, "does not fit camera.size"), big.message.c_str());
    CHECK(st.change("camera.backend", "recorded").refusal == ConfigRefusal::kBadValue);  // no camera.frames
    // nothing was written
    CHECK_FALSE((::access(settings.c_str(), F_OK) == 0));
}

TEST(ConfigChanges, SomeKeysAreNotChangedOverTheLink) {
    auto st = stack({{"camera.frames", "x.y4m", "--frames"}});
    for (const char* key : {"link.device", "link.backend", "store.path", "service.settings_file"}) {
        const ConfigChange ch = st.change(key, "none");
        CHECK_TRUE_TEXT(ch.refusal == ConfigRefusal::kNotOverLink, key);
        CHECK(has(ch.message, "configuration file"));
    }
    // a key the command line sets would never take effect
    const ConfigChange cli = st.change("camera.frames", "other.y4m");
    CHECK(cli.refusal == ConfigRefusal::kNotOverLink);
    CHECK_TRUE_TEXT(has(cli.message, "--frames"), cli.message.c_str());
    // without a settings file nothing can be saved
    auto fixed = ConfigStack::fixed(Config{});
    CHECK(fixed.change("log.level", "debug").refusal == ConfigRefusal::kNotOverLink);
}

TEST(ConfigChanges, ABrokenOrForbiddenSettingsFileIsReportedLikeTheConfigurationFile) {
    easecam::test::spit(settings, "[take]\nmax_seconds = 9999\n");
    auto bad = ConfigStack::assemble({}, conf, {}, file_errors, partial);
    CHECK_FALSE(bad.ok());
    CHECK_TRUE_TEXT(has(file_errors, settings + ":2: take.max_seconds must be"), file_errors.c_str());
    easecam::test::spit(settings, "[link]\ndevice = /dev/ttyUSB9\n");
    CHECK_FALSE(ConfigStack::assemble({}, conf, {}, file_errors, partial).ok());
    CHECK_TRUE_TEXT(has(file_errors, settings + ":2: link.device cannot be set in the settings file"), file_errors.c_str());
    // a temp file left by a power cut in the middle of a save is ignored
    ::unlink(settings.c_str());
    easecam::test::spit(settings + ".tmp", "[take]\nmax_sec");
    CHECK(ConfigStack::assemble({}, conf, {}, file_errors, partial).ok());
}

TEST(ConfigChanges, EveryKeyHasHelpAndAMoment) {
    for (const std::string& key : config_keys()) CHECK_TRUE_TEXT(!config_help(key).empty(), key.c_str());
    CHECK(config_apply("analysis.marker") == ConfigApply::kNextTake);
    CHECK(config_apply("camera.fps") == ConfigApply::kRestart);
    CHECK(config_apply("link.baud") == ConfigApply::kFileOnly);
}
