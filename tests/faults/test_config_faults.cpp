// Bad configuration: every key's bad values are refused with the file, the line and the key,
// all of a file's errors at once, and the same through `--set` and the real easecamd.
#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "config.h"
#include "support/scratch_dir.h"
#include "support/subprocess.h"

#include <CppUTest/TestHarness.h>

using namespace easecam;

namespace {

// Values each key must refuse. A key that takes text refuses "" (empty; camera.id excepted,
// meaning "the first camera"), bytes that are not UTF-8, and control characters.
const std::map<std::string, std::vector<std::string>> kBadValues = {
    {"camera.backend", {"usb", "V4L2", ""}},
    {"camera.device", {"", "/dev/vid\xe9o0", "a\x01b"}},
    {"camera.id", {"\xff"}},
    {"camera.pixel_format", {"RGB3", "grey", ""}},
    {"camera.size", {"160", "161x120", "160x121", "0x0", "-160x120", "160x120x3", "99999x99999", "8192x8192", "axb", ""}},
    {"camera.fps", {"0", "fast", "30/0", "241", "1/2", "-30", "30/", "2147483648", ""}},
    {"camera.buffers", {"1", "17", "four", ""}},
    {"camera.frames", {""}},
    {"camera.realtime", {"maybe", "2", ""}},
    {"camera.drop", {"x", "-3", "3,", "1.5", "1,,2"}},
    {"camera.stall", {"30", "30:", ":500", "a:b", "30:-1", "30:500,"}},
    {"take.max_seconds", {"0", "601", "ten", "1e3", ""}},
    {"take.min_frames", {"1", "1001", ""}},
    {"take.long_press_ms", {"299", "10001", "x"}},
    {"analysis.window", {"big", "0x0", "10", "10x", ""}},
    {"analysis.levels", {"-1", "7", "x"}},
    {"analysis.nbhd", {"5x5", "0x5x5", "11x5x5", "x", ""}},
    {"analysis.speed_cell", {"-1", "65", "x"}},
    {"analysis.region", {"all", ""}},
    {"analysis.illumination", {"bright", ""}},
    {"analysis.offset", {"-1", "1001", "nan", "inf", "x", ""}},
    {"analysis.marker", {"10", "-1,5", "a,b", "1e999,1", "5,", ""}},
    {"analysis.flow", {"sparse", "Patch", "", "patch,dense"}},
    {"analysis.threads", {"-1", "17", "two", "1.5", ""}},
    {"button.backend", {"gpiod", ""}},
    {"button.chip", {""}},
    {"button.line", {"-1", "1024", "x"}},
    {"button.active_low", {"maybe", ""}},
    {"button.pull_up", {"maybe"}},
    {"button.debounce_ms", {"-1", "201", "x"}},
    {"button.script", {""}},
    {"button.fifo", {""}},
    {"led.backend", {"gpiod", ""}},
    {"led.chip", {""}},
    {"led.line", {"-1", "1024"}},
    {"led.active_low", {"2"}},
    {"store.path", {"", "/var/lib/\xff"}},
    {"store.budget_mb", {"-1", "1073741825", "x", "1.5"}},
    {"store.min_free_mb", {"-1", "x"}},
    {"link.backend", {"usb", ""}},
    {"link.device", {""}},
    {"link.baud", {"12345", "9599", "x", "1000000"}},
    {"link.symlink", {""}},
    {"log.level", {"verbose", ""}},
    {"service.watchdog_ms", {"-1", "600001", "x"}},
    {"service.settings_file", {"", "/var/lib/\xff", "a\x01b"}},
};

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_GROUP(ConfigFaults){};

TEST(ConfigFaults, EveryKeysBadValuesNameFileLineAndKey) {
    // The table knows every key, so a new key without bad values to try fails here.
    const auto keys = firmware::config_keys();
    CHECK_EQUAL(keys.size(), kBadValues.size());
    for (const std::string& key : keys) CHECK_TRUE_TEXT(kBadValues.count(key), ("no bad values for " + key).c_str());

    // Round r: one file with the r-th bad value of every key that has one, each on a known line;
    // every one of them must be reported, with its line and key.
    std::size_t rounds = 0;
    for (const auto& [k, v] : kBadValues) rounds = std::max(rounds, v.size());
    int tried = 0;
    for (std::size_t r = 0; r < rounds; ++r) {
        std::string text;
        int line = 0;
        std::map<std::string, int> line_of;
        for (const auto& [key, values] : kBadValues) {
            if (r >= values.size()) continue;
            const std::string section = key.substr(0, key.find('.'));
            text += "[" + section + "]\n";
            ++line;
            text += "  " + key.substr(key.find('.') + 1) + " = " + values[r] + "\n";
            line_of[key] = ++line;
        }
        auto c = firmware::parse_config(text, "/etc/easecam/bad.conf");
        CHECK_FALSE(c.ok());
        const std::string& m = c.error().message;
        for (const auto& [key, at] : line_of) {
            const std::string want = "/etc/easecam/bad.conf:" + std::to_string(at) + ": " + key + " ";
            CHECK_TRUE_TEXT(has(m, want), ("'" + key + " = " + kBadValues.at(key)[r] + "' not reported as " + want + "\n" + m).c_str());
            ++tried;
        }
        CHECK_EQUAL(line_of.size(), static_cast<std::size_t>(std::count(m.begin(), m.end(), '\n') + 1));
    }

    // --set takes the same values through the same setter: the message names the key.
    for (const auto& [key, values] : kBadValues)
        for (const std::string& v : values) {
            firmware::Config cfg;
            auto s = firmware::apply_setting(cfg, key, v);
            CHECK_TRUE_TEXT(!s.ok() && has(s.error().message, key), (key + "=" + v).c_str());
        }
    UT_PRINT(("bad configuration: " + std::to_string(tried) + " bad values of " + std::to_string(keys.size()) +
              " keys, each refused with file, line and key (all of a file's errors at once), and by --set")
                 .c_str());
}

TEST(ConfigFaults, TheRealDaemonRefusesABadFileAndBadSet) {
    test::ScratchDir dir("easecam-config");
    test::spit(dir / "bad.conf", "[camera]\nbackend = recorded\nframes = x.y4m\nsize = 161x120\n\n[take]\nmax_seconds = 0\n");
    auto r = test::run_process({EASECAMD, "--config", dir / "bad.conf"});
    CHECK_EQUAL(2, r.exit_code);
    CHECK_TRUE_TEXT(has(r.err, dir / "bad.conf" + ":4: camera.size must be WIDTHxHEIGHT"), r.err.c_str());
    CHECK_TRUE_TEXT(has(r.err, dir / "bad.conf" + ":7: take.max_seconds must be an integer from 1 to 600"), r.err.c_str());
    auto s = test::run_process({EASECAMD, "--sim", "--frames", "x.y4m", "--set", "link.baud=12345"});
    CHECK_EQUAL(2, s.exit_code);
    CHECK_TRUE_TEXT(has(s.err, "--set link.baud=12345: link.baud must be a standard rate"), s.err.c_str());
    auto c = test::run_process({EASECAMD, "--check-config", "--config", dir / "bad.conf"});
    CHECK_EQUAL(2, c.exit_code);
    UT_PRINT("easecamd: a bad file exits 2 naming file:line:key for each error; a bad --set names the key");
}
