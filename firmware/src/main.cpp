// easecamd: the appliance program. See `easecamd --help`, docs/configuration.md and the README's
// "Simulation" section.
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "config.h"
#include "daemon.h"
#include "easecam/common/log.h"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

int fail_usage(const std::string& message) {
    std::fprintf(stderr, "easecamd: %s\n", message.c_str());
    return kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace easecam;
    using namespace easecam::firmware;
    log::set_program("easecamd");

    CLI::App app{"easecamd: the easecam appliance. Records a take on each pair of button presses, analyses it\n"
                 "(speed, rest offset, gesture segment, timing curve) and stores it for the host tool.\n"
                 "With --sim it runs the same firmware on a recorded Y4M file, a scripted button and a\n"
                 "pseudo-terminal link, and exits when the recording and the script are done."};
    std::string config_path, frames, button, fifo, link, store_dir, drop, stall, log_level;
    std::vector<std::string> sets;
    bool sim = false, stay = false, realtime = false, check = false;
    app.add_option("-c,--config", config_path, "Configuration file (docs/configuration.md)")->check(CLI::ExistingFile);
    app.add_option("--set", sets, "Override one key: --set camera.fps=60 (repeatable)");
    app.add_flag("--sim", sim, "Simulation: recorded camera, scripted button, simulated LED, pseudo-terminal link");
    app.add_option("--frames", frames, "Y4M recording the camera plays (camera.frames)");
    app.add_option("--button", button, "Button script: one '<when> press|release' a line (button.script)");
    app.add_option("--button-fifo", fifo, "Control FIFO taking press, release, click, 'hold SECONDS' (button.fifo)");
    app.add_option("--link", link, "Make PATH a symlink to the pseudo-terminal's peer (link.symlink)");
    app.add_option("--store", store_dir, "Take store folder (store.path)");
    app.add_flag("--stay", stay, "Simulation: keep running (serving the link) after the recording and script end");
    app.add_flag("--realtime", realtime, "Simulation: play the recording at its recorded rate (camera.realtime)");
    app.add_option("--drop", drop, "Simulation: frames of the recording to lose, e.g. 10,11,40 (camera.drop)");
    app.add_option("--stall", stall, "Simulation: FRAME:MS delays, e.g. 30:500 (camera.stall)");
    app.add_option("--log-level", log_level, "error, warning, info (default) or debug (log.level)");
    app.add_flag("--check-config", check, "Check the configuration, print the effective values and exit");
    app.set_version_flag("--version", EASECAM_VERSION);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : kExitUsage;
    }

    Config config;
    const auto set = [&](const std::string& key, const std::string& value, const std::string& origin) {
        if (Status s = apply_setting(config, key, value); !s) {
            fail_usage(origin + ": " + s.error().message);
            return false;
        }
        return true;
    };
    if (sim) {
        if (!set("camera.backend", "recorded", "--sim") || !set("led.backend", "sim", "--sim") ||
            !set("link.backend", "pty", "--sim") || !set("store.path", "easecam-store", "--sim") ||
            !set("button.backend", button.empty() && fifo.empty() ? "none" : "script", "--sim"))
            return kExitUsage;
    }
    if (!config_path.empty()) {
        auto c = load_config(config_path, config);
        if (!c) return fail_usage(c.error().message);
        config = std::move(c.value());
    }
    for (const std::string& kv : sets) {
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos) return fail_usage("--set " + kv + ": want KEY=VALUE");
        if (!set(kv.substr(0, eq), kv.substr(eq + 1), "--set " + kv)) return kExitUsage;
    }
    const std::pair<const std::string*, const char*> flags[] = {
        {&frames, "camera.frames"}, {&button, "button.script"}, {&fifo, "button.fifo"},  {&link, "link.symlink"},
        {&store_dir, "store.path"}, {&drop, "camera.drop"},     {&stall, "camera.stall"}, {&log_level, "log.level"}};
    for (const auto& [value, key] : flags)
        if (!value->empty() && !set(key, *value, std::string("--") + key)) return kExitUsage;
    if (realtime && !set("camera.realtime", "true", "--realtime")) return kExitUsage;
    if (Status s = check_config(config); !s) return fail_usage(s.error().message);

    if (check) {
        std::printf("%s\n", config_to_json(config).dump(2).c_str());
        return 0;
    }
    log::set_level(config.log_level);
    RunOptions run;
    run.sim = sim;
    run.stay = stay;
    run.version = EASECAM_VERSION;
    auto daemon = Daemon::create(config, run);
    if (!daemon) {
        EC_ERROR("%s", daemon.error().message.c_str());
        return kExitFailure;
    }
    return daemon.value()->run();
}
