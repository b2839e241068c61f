// easecamd: the appliance program. See `easecamd --help`, docs/configuration.md and
// docs/simulation.md.
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "config.h"
#include "daemon.h"
#include "easecam/common/log.h"
#include "easecam/hal/gpio.h"
#include "led_pattern.h"
#include "service.h"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

int fail_usage(const std::string& message) {
    std::fprintf(stderr, "easecamd: %s\n", message.c_str());
    return kExitUsage;
}

struct CliOptions {
    std::string config_path, frames, button, fifo, link, store_dir, drop, stall, log_level, settings;
    std::vector<std::string> sets;
    bool sim = false, stay = false, realtime = false, check = false;
    std::string on_bad_config;
};

// The configuration in force: defaults, the --sim presets, the file, the settings file (what
// `easecam config set` saved), --set, then the shortcut flags; checked as a whole
// (ConfigStack). `file_errors` gets what is wrong with the files themselves, and `partial` what
// could be read of them (for the LED of the configuration error).
easecam::Expected<easecam::firmware::ConfigStack> assemble(const CliOptions& o, std::string& file_errors,
                                                           easecam::firmware::Config& partial,
                                                           easecam::firmware::SettingsSource source) {
    using namespace easecam;
    using namespace easecam::firmware;
    std::vector<Setting> presets, overrides;
    if (o.sim) {
        const std::pair<const char*, std::string> sim[] = {
            {"camera.backend", "recorded"}, {"led.backend", "sim"}, {"link.backend", "pty"},
            {"store.path", "easecam-store"},
            {"button.backend", o.button.empty() && o.fifo.empty() ? "none" : "script"}};
        for (const auto& [k, v] : sim) presets.push_back({k, v, "--sim"});
    }
    for (const std::string& kv : o.sets) {
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos) return make_error("--set " + kv + ": want KEY=VALUE");
        overrides.push_back({kv.substr(0, eq), kv.substr(eq + 1), "--set " + kv});
    }
    struct Flag {
        const std::string* value;
        const char* key;
        const char* name;
    };
    const Flag flags[] = {{&o.frames, "camera.frames", "--frames"},   {&o.button, "button.script", "--button"},
                          {&o.fifo, "button.fifo", "--button-fifo"},  {&o.link, "link.symlink", "--link"},
                          {&o.store_dir, "store.path", "--store"},    {&o.drop, "camera.drop", "--drop"},
                          {&o.stall, "camera.stall", "--stall"},      {&o.log_level, "log.level", "--log-level"},
                          {&o.settings, "service.settings_file", "--settings"}};
    for (const Flag& f : flags)
        if (!f.value->empty()) overrides.push_back({f.key, *f.value, f.name});
    if (o.realtime) overrides.push_back({"camera.realtime", "true", "--realtime"});
    return ConfigStack::assemble(presets, o.config_path, overrides, file_errors, partial, source);
}

bool same_file_state(const struct stat& a, const struct stat& b) {
    return a.st_mtim.tv_sec == b.st_mtim.tv_sec && a.st_mtim.tv_nsec == b.st_mtim.tv_nsec && a.st_size == b.st_size &&
           a.st_ino == b.st_ino;
}

// The configuration file (or the settings file) is broken and easecamd runs as a service: blink the configuration
// error on the LED (taken from the keys that did parse), say why in the log and the service
// status, and start over (exec) once the file has been fixed. Never returns unless exec fails.
int wait_for_fixed_config(const CliOptions& options, const easecam::firmware::Config& partial, char** argv) {
    const std::string& path = options.config_path;
    using namespace easecam;
    using namespace easecam::firmware;
    std::unique_ptr<hal::StatusLed> led;
    if (partial.led.backend == LedBackend::kGpio && hal::system_gpio()) {
        if (auto l = hal::GpioLed::open(partial.led.line, *hal::system_gpio())) led = std::move(l.value());
    } else if (partial.led.backend == LedBackend::kSim) {
        led = std::make_unique<hal::SimLed>();
    }
    hal::MonotonicClock clock;
    LedDriver driver(led.get());
    driver.set(LedPattern::kErrorConfig, clock.now_ns());
    service::ready();
    service::status("error: bad configuration (see the log)");
    EC_ERROR("waiting for %s to be fixed", path.c_str());
    const int64_t watchdog = service::watchdog_period_ns();
    // Either file may be the broken one: the configuration file or the settings file.
    const std::string settings = settings_path_for(partial);
    const auto fingerprint = [&] {
        struct stat a {}, b {};
        ::stat(path.c_str(), &a);
        if (!settings.empty()) ::stat(settings.c_str(), &b);
        return std::pair{a, b};
    };
    auto seen = fingerprint();
    int64_t next_check = clock.now_ns();
    int64_t next_ping = clock.now_ns();
    for (;;) {
        const int64_t now = clock.now_ns();
        int64_t wake = std::min(driver.update(now), next_check);
        if (watchdog > 0) wake = std::min(wake, next_ping);
        const int64_t wait_ms = std::max<int64_t>(0, (wake - now) / hal::kNsPerMs);
        ::poll(nullptr, 0, static_cast<int>(std::min<int64_t>(wait_ms, 1000)));
        if (watchdog > 0 && clock.now_ns() >= next_ping) {
            service::watchdog_ping();
            next_ping = clock.now_ns() + watchdog / 2;
        }
        if (clock.now_ns() < next_check) continue;
        next_check = clock.now_ns() + hal::kNsPerSecond;
        const auto now_st = fingerprint();
        if (same_file_state(now_st.first, seen.first) && same_file_state(now_st.second, seen.second)) continue;
        seen = now_st;
        std::string file_errors;
        Config ignored;
        if (auto c = assemble(options, file_errors, ignored, SettingsSource::kSaved); !c) {
            EC_ERROR("%s", c.error().message.c_str());
            continue;
        }
        EC_INFO("%s is fixed: starting over", path.c_str());
        led.reset();
        ::execv("/proc/self/exe", argv);
        EC_ERROR("cannot restart: %s", std::strerror(errno));
        return kExitFailure;
    }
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
    CliOptions o;
    // As a service (systemd gave a notification socket) a broken file is waited out, visibly.
    o.on_bad_config = std::getenv("NOTIFY_SOCKET") ? "wait" : "exit";
    app.add_option("-c,--config", o.config_path, "Configuration file (docs/configuration.md)")->check(CLI::ExistingFile);
    app.add_option("--set", o.sets, "Override one key: --set camera.fps=60 (repeatable)");
    app.add_flag("--sim", o.sim, "Simulation: recorded camera, scripted button, simulated LED, pseudo-terminal link");
    app.add_option("--frames", o.frames, "Y4M recording the camera plays (camera.frames)");
    app.add_option("--button", o.button, "Button script: one '<when> press|release' a line (button.script)");
    app.add_option("--button-fifo", o.fifo, "Control FIFO taking press, release, click, 'hold SECONDS' (button.fifo)");
    app.add_option("--link", o.link, "Make PATH a symlink to the pseudo-terminal's peer (link.symlink)");
    app.add_option("--store", o.store_dir, "Take store folder (store.path)");
    app.add_option("--settings", o.settings,
                   "Where `easecam config set` keeps its changes: a file, auto or none (service.settings_file)");
    app.add_flag("--stay", o.stay, "Simulation: keep running (serving the link) after the recording and script end");
    app.add_flag("--realtime", o.realtime, "Simulation: play the recording at its recorded rate (camera.realtime)");
    app.add_option("--drop", o.drop, "Simulation: frames of the recording to lose, e.g. 10,11,40 (camera.drop)");
    app.add_option("--stall", o.stall, "Simulation: FRAME:MS delays, e.g. 30:500 (camera.stall)");
    app.add_option("--log-level", o.log_level, "error, warning, info (default) or debug (log.level)");
    app.add_flag("--check-config", o.check, "Check the configuration, print the effective values and exit");
    app.add_option("--on-bad-config", o.on_bad_config,
                   "exit (status 2), or wait: blink the error and restart once the file is fixed "
                   "(default: wait under systemd, else exit)")
        ->check(CLI::IsMember({"exit", "wait"}));
    app.set_version_flag("--version", EASECAM_VERSION);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : kExitUsage;
    }

    std::string file_errors;
    Config partial;
    auto config = assemble(o, file_errors, partial, SettingsSource::kSaved);
    if (o.check) {
        if (!config) return fail_usage(config.error().message);
        std::printf("%s\n", config_to_json(config->config()).dump(2).c_str());
        return 0;
    }
    RunOptions run;
    run.sim = o.sim;
    run.stay = o.stay;
    run.version = EASECAM_VERSION;
    std::string failure;  // why a start with the saved settings did not work
    std::unique_ptr<Daemon> daemon;
    if (config) {
        log::set_level(config->config().log_level);
        auto d = Daemon::create(std::move(config.value()), run);
        if (d) daemon = std::move(d.value());
        else failure = d.error().message;
    } else {
        failure = config.error().message;
    }
    if (!daemon) {
        // A saved setting that cannot work (`easecam config set` over the link) must not brick
        // the appliance: start with the last settings that started, and say so.
        std::string fallback_errors;
        Config fallback_partial;
        auto last = assemble(o, fallback_errors, fallback_partial, SettingsSource::kLastWorking);
        if (last && last->is_fallback()) {
            log::set_level(last->config().log_level);
            EC_ERROR("%s", failure.c_str());
            run.settings_fallback = failure;
            if (auto d = Daemon::create(std::move(last.value()), run)) daemon = std::move(d.value());
            else failure = "the last working settings fail too: " + d.error().message;
        }
    }
    if (!daemon) {
        if (config) {
            EC_ERROR("%s", failure.c_str());
            return kExitFailure;
        }
        if (file_errors.empty() || o.on_bad_config == "exit") return fail_usage(failure);
        EC_ERROR("%s", file_errors.c_str());
        return wait_for_fixed_config(o, partial, argv);
    }
    return daemon->run();
}
